"""report.md: the table, the paper's three claims with their statistics, the issue's goals, and
plain words where something does not hold."""

from __future__ import annotations

from typing import Any

from roughnav.experiments.analysis import ALPHA, CLAIMS, COLLISION_RATIO_GOAL, SUCCESS_GOAL


def _ci(x: float, ci: list[float], fmt: str = "{:.1f}") -> str:
    return f"{fmt.format(x)} [{fmt.format(ci[0])}, {fmt.format(ci[1])}]"


def _yes(b: bool) -> str:
    return "**holds**" if b else "**does not hold**"


def render_report(summary: dict[str, Any], config: dict[str, Any], figures: list[str],
                  shield_info: dict[str, Any] | None) -> str:
    seeds = summary["seeds"]
    last = summary["last_cycles"]
    conds = summary["conditions"]
    out: list[str] = []
    w = out.append
    w("# roughnav reproduce: Q-learning vs. the rough-set hybrid\n")
    w(f"Paper protocol (section 5): simple world {config['simple_cycles']} cycles; complex world "
      f"{config['complex_cycles']} cycles from scratch and continued from the simple-world "
      f"Q-table (\"transfer\"); methods {', '.join(config['methods'])}; {seeds} seeds. "
      f"Intervals are 95% percentile-bootstrap intervals of the mean over seeds.\n")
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
    w("## The paper's claims\n")
    w(f"Hybrid against tabular Q-learning over the {seeds} seeds, one-sided Mann–Whitney U "
      f"(α = {ALPHA}). Effect = rank-biserial correlation, +1 when every hybrid run is better than "
      "every Q-learning run, 0 for no difference, −1 for the reverse.\n")
    for name, (text, where, measure) in CLAIMS.items():
        c = summary["claims"][name]
        if c.get("p_value") is None:
            w(f"- {text} ({where}): not tested — {c.get('note', '')}.")
            continue
        what = "mean steps per cycle over all cycles" if measure == "steps_mean" else \
            "total collisions"
        ratio = f", ratio {c['ratio']:.2f}" if c.get("ratio") is not None else ""
        w(f"- {text} ({where}, {what}): {_yes(c['holds'])}. Hybrid {c['hybrid_mean']:.1f} vs. "
          f"Q-learning {c['qlearning_mean']:.1f}{ratio}; effect {c['effect']:+.2f}, "
          f"p = {c['p_value']:.3g}.")
        if not c["holds"]:
            if c["effect"] <= 0:
                w("  The hybrid is not better here: the data go the other way or show no "
                  "difference.")
            else:
                w("  The hybrid is ahead on average, but not significantly.")
    w("")
    w("## Goals\n")
    g = summary["goals"]
    for start in ("scratch", "transfer"):
        col = g.get(f"complex/{start}/collisions")
        st = g.get(f"complex/{start}/steps")
        if col is None or st is None:
            continue
        ratio = "n/a" if col["ratio"] is None else f"{col['ratio']:.3f}"
        w(f"- complex/{start}: hybrid collisions / Q-learning collisions = {ratio} "
          f"(goal ≤ {COLLISION_RATIO_GOAL} with disjoint intervals): {_yes(col['holds'])}.")
        w(f"- complex/{start}: steps per cycle over the last {last} cycles, hybrid "
          f"{st['hybrid']:.1f} vs. Q-learning {st['qlearning']:.1f} (goal: not significantly "
          f"worse, p = {st['p_worse']:.3g}, and not above Q-learning's interval): "
          f"{_yes(st['holds'])}.")
    s = g["success"]
    if s["holds"]:
        w(f"- success ≥ {SUCCESS_GOAL:.0%} in the last {last} cycles in every condition: "
          "**holds**.")
    else:
        below = ", ".join(f"{k} {100 * v:.0f}%" for k, v in s["below"].items())
        w(f"- success ≥ {SUCCESS_GOAL:.0%} in the last {last} cycles in every condition: "
          f"**does not hold** ({below}).")
    w("")
    diag = summary.get("diagnosis") or {}
    col_fail = [k for k, v in g.items() if k.endswith("/collisions") and not v["holds"]]
    pace_fail = [k for k, v in g.items() if not k.endswith("/collisions") and not v["holds"]]
    if col_fail or pace_fail:
        w("## Why a goal does not hold\n")
    if diag and col_fail:
        w("Plain Q-learning's collisions seen through the shield: the share made with an action "
          "the rules forbid in that state bounds what the rules can prevent (were the robot to "
          "visit the same states). Collisions in states the table does not describe cannot be "
          "prevented by it at all.\n")
        for key, d in diag.items():
            if not d.get("collisions"):
                continue
            top = "; ".join(f"{k} {100 * v:.1f}%" for k, v in d["top_allowed_collisions"].items())
            w(f"- {key}: {100 * d['forbidden_share']:.0f}% of Q-learning's "
              f"{d['collisions']} collisions (all seeds) were made with a forbidden action, "
              f"{100 * d['restricted_state_share']:.0f}% in a state where the rules restrict "
              f"anything. Most frequent collisions the rules allow: {top}.")
        w("")
        w("So the rules can remove at most that share of the collisions directly (more only "
          "by changing where the robot goes). The rules induced from Table 1 have no Disahead "
          "condition (the reduct drops it): with an obstacle straight ahead and neither side "
          "near, the table says nothing and every move is allowed.\n")
    stalled = summary.get("stalls") or {}
    if pace_fail and stalled:
        w("Steps and success: the shielded robots that fail are held in front of a gap. Seeds "
          f"that reach the goal in fewer than half of the last {last} cycles:\n")
        for cond, st in stalled.items():
            seeds = ", ".join(
                f"{x['seed']} ({100 * x['success']:.0f}% success, "
                f"{x['back_moves_per_cycle']:.0f} back moves per cycle)" for x in st["seeds"])
            other = st.get("steps_last_other_seeds")
            q = conds.get(cond.rsplit("/", 1)[0] + "/qlearning")
            tail = ""
            if other is not None and q is not None:
                tail = (f"; the other seeds take {other:.1f} steps per cycle (Q-learning "
                        f"{q['steps_last20_mean']:.1f})")
            w(f"- {cond}: {len(st['seeds'])} of {st['of']}: {seeds}{tail}.")
        w("")
        w("Where both sides read 'danger' (a gap narrower than about twice d_s plus the body), "
          "the rules forbid all five actions and the robot backs off; the greedy policy then "
          "steps into the same gap again, and the robot oscillates there until the cycle's step "
          "limit. The sweep over state coding, zone geometry, action frame, domain and back move that chose "
          "this configuration is in docs/experiments.md.\n")
    captured = _captured(conds)
    if captured:
        w("## How much of the attainable safety the rules capture\n")
        w("(Q-learning collisions − hybrid collisions) / (Q-learning collisions − oracle "
          "collisions), the oracle being a perfect one-step geometric shield:\n")
        for k, v in captured.items():
            w(f"- {k}: {100 * v:.0f}%")
        w("")
    w("## Set-up\n")
    if shield_info:
        w(f"- Shield: rules `{config['rules']}`, domain `{config['shield_domain']}`: "
          f"{shield_info['restricted_states']} of 256 states restricted, "
          f"{shield_info['blocked_states']} with all five actions forbidden (back move).")
    lc = config["learner"]
    w(f"- Learner: α = {lc['alpha']}, γ = {lc['gamma']}, {lc['exploration']} exploration, "
      f"T = {lc['temperature']} × {lc['temperature_decay']}^cycle, floor {lc['temperature_min']};"
      f" Q init {lc['q_init']}; bootstrap over `{lc['bootstrap']}` actions; on collision "
      f"`{lc['on_collision']}`; transfer schedule "
      f"`{config['transfer_schedule']}`.")
    sim = config["sim"]
    w(f"- Simulator: action frame `{sim['action_frame']}`, zones facing the "
      f"`{sim.get('zone_frame', 'heading')}` frame, d_s = {sim['d_s']}, d_r = "
      f"{sim['d_r']}, step {sim['step_length']}, robot radius {sim['robot_radius']}, "
      f"max {sim['max_steps']} steps per cycle, noise {sim['noise_std']}.")
    w("- Why these settings, and what the paper's rules as published achieve: "
      "docs/experiments.md.")
    w("")
    w("## Figures\n")
    for f in figures:
        w(f"- [{f}]({f})")
    w("")
    return "\n".join(out)


def _captured(conds: dict[str, Any]) -> dict[str, float]:
    out = {}
    for key in sorted({c.rsplit("/", 1)[0] for c in conds}):
        q, h, o = (conds.get(f"{key}/{m}") for m in ("qlearning", "hybrid", "oracle"))
        if q and h and o:
            gap = q["collisions_total_mean"] - o["collisions_total_mean"]
            if gap > 0:
                out[key] = (q["collisions_total_mean"] - h["collisions_total_mean"]) / gap
    return out
