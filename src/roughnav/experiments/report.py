"""report.md: the results table, the paper's three claims and the goals for each rule method, and
the measurements that explain them: false alarms, the random walk under each shield, the price
of a collision, stalled runs, where Q-learning's collisions fall under each shield.

Every sentence with a number is computed from summary.json; nothing is written for one rule
source in particular."""

from __future__ import annotations

from typing import Any

from roughnav.agents.methods import METHOD_LABELS
from roughnav.experiments.analysis import (
    ALPHA,
    CLAIMS,
    COLLISION_PRICES,
    FAITHFUL_GOALS,
    LEARNED_GOALS,
)


def _ci(x: float, ci: list[float], fmt: str = "{:.1f}") -> str:
    return f"{fmt.format(x)} [{fmt.format(ci[0])}, {fmt.format(ci[1])}]"


def _yes(b: bool) -> str:
    return "**holds**" if b else "**does not hold**"


def _pct(x: float | None) -> str:
    return "n/a" if x is None else f"{100 * x:.0f}%"


def render_report(summary: dict[str, Any], config: dict[str, Any], figures: list[str],
                  viewer: str | None = None) -> str:
    seeds = summary["seeds"]
    last = summary["last_cycles"]
    conds = summary["conditions"]
    methods = list(summary["claims"])
    out: list[str] = []
    w = out.append
    w("# roughnav reproduce: Q-learning vs. rough-set shields\n")
    w(f"Paper protocol (section 5): simple world {config['simple_cycles']} cycles; complex world "
      f"{config['complex_cycles']} cycles from scratch and continued from the simple-world "
      f"Q-table (\"transfer\"); methods {', '.join(config['methods'])}; {seeds} seeds. "
      f"Intervals are 95% percentile-bootstrap intervals of the mean over seeds.\n")
    for m in config["methods"]:
        w(f"- `{m}`: {METHOD_LABELS.get(m, m)}")
    w("")
    _results(w, conds, last)
    _navigation(w, summary, last)
    for m in methods:
        _claims(w, summary, m, seeds)
        _goals(w, summary, m, last)
    _false_alarms(w, summary)
    _random_walk(w, summary)
    _collision_price(w, summary)
    _stalls(w, summary, last)
    _diagnosis(w, summary)
    _captured(w, conds, methods)
    _setup(w, config)
    if viewer is not None:
        w("## Replay viewer\n")
        w(viewer + "\n")
    w("## Figures\n")
    for f in figures:
        w(f"- [{f}]({f})")
    w("")
    return "\n".join(out)


def _results(w: Any, conds: dict[str, Any], last: int) -> None:
    w("## Results\n")
    w(f"| world / start / method | total collisions | steps per cycle (last {last}) | "
      f"success (last {last}) | steps per cycle (all) | shield interventions |")
    w("|---|---|---|---|---|---|")
    for c, s in conds.items():
        w(f"| {c} | {_ci(s['collisions_total_mean'], s['collisions_total_ci'])} | "
          f"{_ci(s['steps_last20_mean'], s['steps_last20_ci'])} | "
          f"{_ci(100 * s['success_rate'], [100 * v for v in s['success_rate_ci']], '{:.0f}')}% | "
          f"{_ci(s['steps_mean'], s['steps_mean_ci'])} | {s['interventions_mean']:.0f} |")
    w("")


def _claims(w: Any, summary: dict[str, Any], method: str, seeds: int) -> None:
    w(f"## The paper's claims: {METHOD_LABELS.get(method, method)}\n")
    w(f"`{method}` against tabular Q-learning over the {seeds} seeds, one-sided Mann–Whitney U "
      f"(α = {ALPHA}). Effect = rank-biserial correlation, +1 when every `{method}` run is "
      "better than every Q-learning run, 0 for no difference, −1 for the reverse.\n")
    for name, (text, where, measure) in CLAIMS.items():
        c = summary["claims"][method][name]
        if c.get("p_value") is None:
            w(f"- {method} {text} ({where}): not tested — {c.get('note', '')}.")
            continue
        what = "mean steps per cycle over all cycles" if measure == "steps_mean" else \
            "total collisions"
        ratio = f", ratio {c['ratio']:.2f}" if c.get("ratio") is not None else ""
        w(f"- {method} {text} ({where}, {what}): {_yes(c['holds'])}. {c['method_mean']:.1f} vs. "
          f"Q-learning {c['qlearning_mean']:.1f}{ratio}; effect {c['effect']:+.2f}, "
          f"p = {c['p_value']:.3g}.")
        if not c["holds"]:
            w("  Not better here: the data go the other way or show no difference."
              if c["effect"] <= 0 else "  Ahead on average, but not significantly.")
    w("")


def _goals(w: Any, summary: dict[str, Any], method: str, last: int) -> None:
    g = summary["goals"].get(method, {})
    if not g:
        return
    learned = method == "hybrid-learned"
    spec = LEARNED_GOALS if learned else FAITHFUL_GOALS
    w(f"## Goals: {method}\n")
    for key, v in g.items():
        if key == "success":
            continue
        start = key.split("/")[1]
        if key.endswith("/collisions"):
            ratio = "n/a" if v["ratio"] is None else f"{v['ratio']:.3f}"
            w(f"- complex/{start}: collisions / Q-learning's = {ratio} (goal ≤ "
              f"{spec['collision_ratio']} with disjoint intervals): {_yes(v['holds'])}.")
        elif key.endswith("/steps_all"):
            oracle = ("the oracle was not run" if v["oracle_ratio"] is None
                      else f"the oracle's {v['oracle_ratio']:.3f} + {spec['oracle_margin']}")
            verdict = "not measured" if v["holds"] is None else _yes(v["holds"])
            w(f"- complex/{start}: steps per cycle over all cycles / Q-learning's = "
              f"{v['ratio']:.3f} (goal ≤ {oracle}): {verdict}.")
        elif key.endswith("/steps_last"):
            w(f"- complex/{start}: steps per cycle over the last {last} cycles / Q-learning's = "
              f"{v['ratio']:.3f} (goal ≤ {spec['last_ratio']}): {_yes(v['holds'])}.")
        elif key.endswith("/steps"):
            w(f"- complex/{start}: steps per cycle over the last {last} cycles, {v['method']:.1f}"
              f" vs. Q-learning {v['qlearning']:.1f} (goal: not significantly worse, p = "
              f"{v['p_worse']:.3g}, and not above Q-learning's interval): {_yes(v['holds'])}.")
    s = g["success"]
    below = ", ".join(f"{k} {100 * v:.0f}%" for k, v in s["below"].items())
    w(f"- success ≥ {spec['success']:.0%} in the last {last} cycles in every condition: "
      f"{_yes(s['holds'])}" + (f" ({below})." if below else "."))
    w("")


def _false_alarms(w: Any, summary: dict[str, Any]) -> None:
    fa = summary.get("false_alarms") or {}
    if not any(fa.values()):
        return
    w("## False alarms: the shields against the geometry\n")
    w("At every decision of a rule method the rules' verdict is checked against the oracle's "
      "exact swept-disk test at the robot's pose: an all-forbidden decision with a free action, "
      "and a forbidden action that would not have touched anything, are false alarms.\n")
    w("| method | world / start | decisions | all five forbidden | … of them with a free "
      "action | forbidden actions | … of them physically free |")
    w("|---|---|---|---|---|---|---|")
    for m, by in fa.items():
        for key, a in by.items():
            w(f"| {m} | {key} | {a['decisions']} | {a['all_forbidden_decisions']} "
              f"({_pct(a['all_forbidden_share'])}) | {_pct(a['all_forbidden_with_free_share'])}"
              f" | {a['forbidden_actions']} | {_pct(a['forbidden_free_share'])} |")
    w("")


def _random_walk(w: Any, summary: dict[str, Any]) -> None:
    rw = summary.get("random_walk")
    if not rw:
        return
    w("## The random walk under each shield\n")
    w("Uniform actions among those the shield allows, no learning, in the complex world "
      "(`qlearning`'s shield is none): what a shield does to exploration before anything is "
      "learned.\n")
    w("| shield of | collisions per 100 decisions | back moves per 100 decisions | decisions "
      "restricted | cycles reaching the goal | steps per cycle |")
    w("|---|---|---|---|---|---|")
    for m, v in rw.items():
        w(f"| {m} | {v['collisions_per_100_decisions']:.2f} | "
          f"{v['back_moves_per_100_decisions']:.1f} | {_pct(v['restricted_share'])} | "
          f"{_pct(v['reached_share'])} | {v['steps_per_cycle']:.0f} |")
    w("")


def _collision_price(w: Any, summary: dict[str, Any]) -> None:
    cp = summary.get("collision_price") or {}
    if not any(cp.values()):
        return
    w("## \"Learns faster\" and the price of a collision\n")
    w("Steps per cycle over all cycles, each collision also charged k decisions (the time a "
      "real robot loses at a bump), as a ratio to Q-learning's; **bold**: faster, one-sided "
      f"Mann–Whitney p < {ALPHA}.\n")
    w("| method | world / start | " + " | ".join(f"k = {k}" for k in COLLISION_PRICES) + " |")
    w("|---|---|" + "---|" * len(COLLISION_PRICES))
    for m, by in cp.items():
        for key, per in by.items():
            cells = []
            for k in COLLISION_PRICES:
                v = per[str(k)]
                cell = f"{v['ratio']:.2f}"
                cells.append(f"**{cell}**" if v["faster"] else cell)
            w(f"| {m} | {key} | " + " | ".join(cells) + " |")
    w("")


def _stalls(w: Any, summary: dict[str, Any], last: int) -> None:
    stalled = summary.get("stalls") or {}
    w("## Stalled runs\n")
    if not stalled:
        w(f"No run of a shielded method reached the goal in fewer than half of its last {last} "
          "cycles.\n")
        return
    w(f"Runs that reached the goal in fewer than half of their last {last} cycles, with the "
      "states they spent most decisions in (over the whole run; a stalled cycle takes the step "
      "limit) and what the shield forbids there:\n")
    for cond, st in stalled.items():
        w(f"- {cond}: {len(st['seeds'])} of {st['of']}"
          + (f"; the other seeds take {st['steps_last_other_seeds']:.1f} steps per cycle"
             if st.get("steps_last_other_seeds") is not None else "") + ".")
        for x in st["seeds"]:
            states = "; ".join(
                f"{s['state']} {_pct(s['share'])}"
                + (" (all five forbidden)" if s["all_forbidden"]
                   else f" (forbids {', '.join(map(str, s['forbidden']))})" if s["forbidden"]
                   else "")
                for s in x["states"])
            w(f"  - seed {x['seed']}: {_pct(x['success'])} success, "
              f"{x['back_moves_per_cycle']:.0f} back moves and {x['collisions_per_cycle']:.1f} "
              f"collisions per cycle at the end; most decisions in {states}.")
    w("")


def _diagnosis(w: Any, summary: dict[str, Any]) -> None:
    diag = summary.get("diagnosis") or {}
    if not any(diag.values()):
        return
    w("## Where plain Q-learning collides, seen through each shield\n")
    w("The share of Q-learning's collisions made with an action a shield forbids in that state "
      "bounds what that shield can prevent directly (were the robot to visit the same states); "
      "collisions in states a table does not restrict cannot be prevented by it.\n")
    for m, by in diag.items():
        for key, d in by.items():
            if not d.get("collisions"):
                continue
            top = "; ".join(f"{k} {100 * v:.1f}%" for k, v in d["top_allowed_collisions"].items())
            w(f"- {m}, {key}: {_pct(d['forbidden_share'])} of Q-learning's {d['collisions']} "
              f"collisions were made with a forbidden action, "
              f"{_pct(d['restricted_state_share'])} in a restricted state. Most frequent "
              f"collisions it allows: {top or 'none'}.")
    w("")


def _captured(w: Any, conds: dict[str, Any], methods: list[str]) -> None:
    rows = []
    for m in methods:
        for key in sorted({c.rsplit("/", 1)[0] for c in conds}):
            q, h, o = (conds.get(f"{key}/{x}") for x in ("qlearning", m, "oracle"))
            if q and h and o:
                gap = q["collisions_total_mean"] - o["collisions_total_mean"]
                if gap > 0:
                    rows.append((m, key, (q["collisions_total_mean"]
                                          - h["collisions_total_mean"]) / gap))
    if not rows:
        return
    w("## How much of the attainable safety each shield captures\n")
    w("(Q-learning collisions − method's collisions) / (Q-learning collisions − oracle "
      "collisions), the oracle being a perfect one-step geometric shield:\n")
    for m, key, v in rows:
        w(f"- {m}, {key}: {100 * v:.0f}%")
    w("")


def _setup(w: Any, config: dict[str, Any]) -> None:
    w("## Set-up\n")
    for m, info in (config.get("shields") or {}).items():
        if info is None:
            continue
        source = (f"rules `{config['rules']}`, domain `{config['shield_domain']}`"
                  if m == "hybrid" else "rules learned from experience")
        if info.get("conditions") == "sonars":
            w(f"- {m}: {source}: {info['rules']} rules over the individual sonars "
              f"({', '.join(info['attributes'])}); fallback `{info['fallback']}`, online "
              f"refinement {'on' if info['online'] else 'off'}.")
            continue
        w(f"- {m}: {source}: {info['restricted_states']} of 256 states restricted, "
          f"{info['blocked_states']} with all five actions forbidden.")
    if "hybrid-learned" in config.get("methods", ()):
        lr = config["learned_rules"]
        practice = (f"- Learned rules: plain Q-learning practised {lr['cycles']} cycles in each "
                    f"of {lr['worlds']} random training worlds ({lr['circles'][0]}–"
                    f"{lr['circles'][1]} circles, seed {lr['seed']}); ")
        if lr.get("conditions", "zones") == "sonars":
            w(practice + f"conditions: the nine sonars at {lr['levels']} "
              f"{lr.get('spacing', 'uniform')} levels, Disgoal and "
              f"the last move; per action a state is blocked where more than "
              f"{lr['threshold']:.0%} of its tries collided; a greedy ε-reduct (ε = "
              f"{lr['epsilon']}) per action, minimal certain rules on it, learned again after "
              f"each of {lr.get('rounds', 0)} practice rounds under the shield; fallback "
              f"`{lr['fallback']}`, online refinement {'on' if lr['online'] else 'off'}"
              f"{', loop breaker on' if lr.get('loop_breaker') else ''} (the "
              "tables, the reducts and the rules: `rules_learned/`).")
        else:
            w(practice + f"an action is forbidden where it was tried at least "
              f"{lr['min_visits']} times and collided in more than {lr['threshold']:.0%} of "
              f"them; reduced with the `{lr['method']}` matrix; fallback "
              f"`{lr.get('fallback', 'retreat_yield')}` (the table, the reduction and the "
              "rules: `rules_learned/`).")
    lc = config["learner"]
    w(f"- Learner: α = {lc['alpha']}, γ = {lc['gamma']}, {lc['exploration']} exploration, "
      f"T = {lc['temperature']} × {lc['temperature_decay']}^cycle, floor {lc['temperature_min']};"
      f" Q init {lc['q_init']}; bootstrap over `{lc['bootstrap']}` actions; on collision "
      f"`{lc['on_collision']}`; all forbidden: `{lc['on_all_forbidden']}` (the faithful "
      f"hybrid's); transfer schedule `{config['transfer_schedule']}`.")
    sim = config["sim"]
    w(f"- Simulator: action frame `{sim['action_frame']}`, zones facing the "
      f"`{sim.get('zone_frame', 'heading')}` frame, d_s = {sim['d_s']}, d_r = "
      f"{sim['d_r']}, step {sim['step_length']}, robot radius {sim['robot_radius']}, "
      f"max {sim['max_steps']} steps per cycle, noise {sim['noise_std']}.")
    w("- Why these settings, and what the paper's rules as published achieve: "
      "docs/experiments.md.")
    w("")


def _navigation(w: Any, summary: dict[str, Any], last: int) -> None:
    """The navigation metrics (roughnav.experiments.navigation), when the summary has them."""
    nav = summary.get("navigation")
    if nav is None:
        return
    w("## Navigation metrics\n")
    sp = "; ".join(f"{name} world: {v['search']}" for name, v in nav["shortest_path"].items())
    w(f"SPL (Anderson et al. 2018) against the exact shortest path over the robot's own moves, "
      f"lengths in decisions: {sp}. Means over seeds of each run's last {last} cycles; "
      "clearance: the smallest gap between body and obstacles in a cycle (m), its mean, and the "
      "smallest of all cycles.\n")
    w("| world / start / method | success | SPL | decisions | path (m) | collisions per cycle | "
      "time-outs | min clearance (mean / min) | SPL (all cycles) |")
    w("|---|---|---|---|---|---|---|---|---|")

    def f(x: float | None, fmt: str = "{:.2f}") -> str:
        return "n/a" if x is None else fmt.format(x)

    for c, s in nav["conditions"].items():
        w(f"| {c} | {f(s['success_last'], '{:.0%}')} | {f(s['spl_last'], '{:.3f}')} | "
          f"{f(s['decisions_last'], '{:.1f}')} | {f(s['path_length_last'])} | "
          f"{f(s['collisions_last'])} | {f(s['timeout_last'], '{:.0%}')} | "
          f"{f(s['min_clearance_last'], '{:.3f}')} / {f(s['min_clearance_min'], '{:.3f}')} | "
          f"{f(s['spl_all'], '{:.3f}')} |")
    w("")
