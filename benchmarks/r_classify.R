# R RoughSets' four rule classifiers on train/test splits: the peer of
# benchmarks/bench_classify.py, which writes the splits and reads what this prints.
#
#   Rscript benchmarks/r_classify.R [--lib DIR] [--time-limit SEC] [--numeric COLS]
#                                   [--classifiers NAMES] TRAIN.csv TEST.csv [TRAIN.csv TEST.csv ...]
#   Rscript benchmarks/r_classify.R [--lib DIR] --check   (is RoughSets there? its version)
#
# --lib DIR is searched before R's own library paths (which R_LIBS sets as usual).
# Each CSV has a header; the last column is the decision; every cell is read as text (a label,
# "?" and "NA" included) except in the --numeric columns (1-based, comma separated), which are
# numbers and are cut on the training split with R's local discernibility heuristic at its
# defaults (D.discretization.RST(type.method = "local.discernibility"): at most 2 cuts per
# attribute, the method of RoughSetClassifier's default discretizer).
#
# --classifiers runs only the named ones (comma separated; default all four, as below).
# The classifiers, at the defaults their documentation shows, then predict(rules, test):
#   indiscernibility  RI.indiscernibilityBasedRules.RST(train, reduct), the reduct as in its
#                     example: FS.reduct.computation(train, method = "permutation.heuristic",
#                     permutation = FALSE)
#   LEM2              RI.LEM2Rules.RST(train)        (voting: X.ruleStrength, the default)
#   AQ                RI.AQRules.RST(train)          (confidence = 1, timesCovered = 1)
#   CN2               RI.CN2Rules.RST(train)         (K = 3)
#
# Output, one tab-separated line per split and classifier:
#   result <split number, from 1> <classifier> <accuracy, %> <seconds>
#   result <split number> <classifier> error|timeout <seconds> <message>
# A classifier that ran out of time (--time-limit, elapsed seconds per fit + predict; default
# 600) is not run on the later splits ("timeout", 0 s); reading and discretising a split has the
# same limit. Bad arguments: one line on stderr, exit 2.

CLASSIFIERS <- c("indiscernibility", "LEM2", "AQ", "CN2")

fail <- function(msg) {
  cat("r_classify.R: ", msg, "\n", sep = "", file = stderr())
  quit(save = "no", status = 2)
}

parse_args <- function(args) {
  opts <- list(lib = NULL, time_limit = 600, numeric = integer(0), files = character(0),
               check = FALSE, classifiers = CLASSIFIERS)
  i <- 1
  while (i <= length(args)) {
    a <- args[[i]]
    if (a %in% c("--lib", "--time-limit", "--numeric", "--classifiers")) {
      if (i == length(args)) fail(paste0(a, " needs a value"))
      v <- args[[i + 1]]
      if (a == "--lib") {
        opts$lib <- v
      } else if (a == "--classifiers") {
        names <- strsplit(v, ",", fixed = TRUE)[[1]]
        if (length(names) == 0 || !all(names %in% CLASSIFIERS))
          fail(paste0("--classifiers wants names from ", paste(CLASSIFIERS, collapse = ", "),
                      ", got '", v, "'"))
        opts$classifiers <- names
      } else if (a == "--time-limit") {
        t <- suppressWarnings(as.numeric(v))
        if (is.na(t) || t <= 0) fail(paste0("--time-limit wants a positive number of seconds, got '", v, "'"))
        opts$time_limit <- t
      } else {
        cols <- suppressWarnings(as.integer(strsplit(v, ",", fixed = TRUE)[[1]]))
        if (length(cols) == 0 || any(is.na(cols)) || any(cols < 1))
          fail(paste0("--numeric wants 1-based column numbers separated by commas, got '", v, "'"))
        opts$numeric <- cols
      }
      i <- i + 2
    } else if (a == "--check") {
      opts$check <- TRUE
      i <- i + 1
    } else if (startsWith(a, "--")) {
      fail(paste0("unknown option '", a,
                  "' (options: --lib DIR, --time-limit SEC, --numeric COLS, --classifiers NAMES, --check)"))
    } else {
      opts$files <- c(opts$files, a)
      i <- i + 1
    }
  }
  if (opts$check) {
    if (length(opts$files) > 0) fail("--check takes no files")
    return(opts)
  }
  if (length(opts$files) == 0 || length(opts$files) %% 2 != 0)
    fail(paste0("give pairs of files TRAIN.csv TEST.csv (got ", length(opts$files), " files)"))
  for (f in opts$files) if (!file.exists(f)) fail(paste0("no such file: ", f))
  opts
}

read_split <- function(file) {
  utils::read.csv(file, colClasses = "character", na.strings = character(0),
                  check.names = FALSE, strip.white = TRUE)
}

# (training table, test table without the decision, the test decisions)
tables <- function(train_file, test_file, numeric) {
  tr <- read_split(train_file)
  te <- read_split(test_file)
  m <- ncol(tr) - 1
  if (ncol(te) != ncol(tr)) stop(sprintf("%s has %d columns, %s %d", train_file, ncol(tr),
                                         test_file, ncol(te)))
  if (any(numeric > m)) stop(sprintf("--numeric names a column beyond the %d attributes", m))
  truth <- te[[m + 1]]
  for (j in numeric) {
    tr[[j]] <- as.numeric(tr[[j]])
    te[[j]] <- as.numeric(te[[j]])
  }
  labels <- setdiff(seq_len(m), numeric)
  train <- SF.asDecisionTable(tr, decision.attr = m + 1, indx.nominal = c(labels, m + 1))
  test <- SF.asDecisionTable(te[, seq_len(m), drop = FALSE], indx.nominal = labels)
  if (length(numeric) > 0) {
    cuts <- D.discretization.RST(train, type.method = "local.discernibility")
    train <- SF.applyDecTable(train, cuts)
    test <- SF.applyDecTable(test, cuts)
  }
  list(train = train, test = test, truth = truth)
}

fit <- function(name, train) {
  switch(name,
         indiscernibility = RI.indiscernibilityBasedRules.RST(
           train, FS.reduct.computation(train, method = "permutation.heuristic",
                                        permutation = FALSE)),
         LEM2 = RI.LEM2Rules.RST(train),
         AQ = RI.AQRules.RST(train),
         CN2 = RI.CN2Rules.RST(train))
}

one_line <- function(text) gsub("[\t\r\n]+", " ", trimws(text))

main <- function() {
  opts <- parse_args(commandArgs(trailingOnly = TRUE))
  lib <- c(opts$lib, .libPaths())
  ok <- suppressPackageStartupMessages(requireNamespace("RoughSets", lib.loc = lib, quietly = TRUE))
  if (!ok) fail(paste0("R package RoughSets not found (library paths: ", paste(lib, collapse = ", "), ")"))
  suppressPackageStartupMessages(library(RoughSets, lib.loc = lib))
  cat("version\tRoughSets ", as.character(utils::packageVersion("RoughSets", lib.loc = lib)),
      "\t", R.version.string, "\n", sep = "")
  if (opts$check) return(invisible())
  timed_out <- character(0)
  for (k in seq_len(length(opts$files) / 2)) {
    data <- if (length(timed_out) == length(opts$classifiers)) NULL else tryCatch({
      setTimeLimit(elapsed = opts$time_limit, transient = TRUE)
      d <- tables(opts$files[[2 * k - 1]], opts$files[[2 * k]], opts$numeric)
      setTimeLimit()
      d
    }, error = function(e) {
      setTimeLimit()
      e
    })
    if (inherits(data, "error") && grepl("time limit", conditionMessage(data)))
      timed_out <- opts$classifiers  # the discretisation alone took the time of a fit
    for (name in opts$classifiers) {
      if (inherits(data, "error")) {
        status <- if (grepl("time limit", conditionMessage(data))) "timeout" else "error"
        cat("result\t", k, "\t", name, "\t", status, "\t0\t",
            one_line(paste("reading or discretising:", conditionMessage(data))), "\n", sep = "")
        next
      }
      if (name %in% timed_out) {
        cat("result\t", k, "\t", name, "\ttimeout\t0\tout of time on an earlier split\n", sep = "")
        next
      }
      t0 <- proc.time()[["elapsed"]]
      res <- tryCatch({
        setTimeLimit(elapsed = opts$time_limit, transient = TRUE)
        rules <- fit(name, data$train)
        guess <- predict(rules, data$test)$predictions
        setTimeLimit()
        100 * mean(as.character(guess) == data$truth)
      }, error = function(e) {
        setTimeLimit()
        e
      })
      dt <- proc.time()[["elapsed"]] - t0
      if (inherits(res, "error")) {
        msg <- one_line(conditionMessage(res))
        status <- if (grepl("time limit", msg)) "timeout" else "error"
        if (status == "timeout") timed_out <- c(timed_out, name)
        cat("result\t", k, "\t", name, "\t", status, "\t", sprintf("%.2f", dt), "\t", msg, "\n", sep = "")
      } else {
        cat("result\t", k, "\t", name, "\t", sprintf("%.4f", res), "\t", sprintf("%.2f", dt), "\n", sep = "")
      }
      flush(stdout())
    }
  }
}

main()
