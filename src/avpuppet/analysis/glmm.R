# avpuppet analyze --glmm: a logistic mixed model of trial correctness through lme4 (glmm.h).
# Compiled into the binary (CMake reads this file) and written beside the trial table it fits;
# the report folder keeps a copy, so `Rscript glmm.R glmm_trials.csv OUT` refits it.
#
# Usage: Rscript glmm.R TRIALS.csv OUT_DIR
#   TRIALS.csv: participant,item,modality,snr,vowel,correct (one row per test trial; snr "clear"
#   or the dB). Writes OUT_DIR/fixed.csv (term,estimate,se,z,p) and OUT_DIR/info.tsv (key, then
#   values, tab-separated).
#
# Fixed effects: correct ~ modality * snr * vowel (treatment contrasts; the factors with one
# level left out). Reference levels: the first modality present in HAO, HAV, AAO, AAV order,
# Clear (else the highest SNR), the first vowel in sorted order. SNR is a factor: the noise
# levels are few and the effect of noise is not linear in logit.
# Random effects: the richest of these that converges without a warning and is not singular,
# tried in this order (view = 1 for an audiovisual modality, 0 for auditory-only; terms whose
# grouping factor has one level, or slopes of a view that does not vary, are dropped):
#   (1 + view | participant) + (1 + view | item)
#   (1 + view | participant) + (1 | item)
#   (1 + view | participant)
#   (1 | participant) + (1 | item)
#   (1 | participant)
# If none converges cleanly the last that fitted is reported with its warnings.
# Exit status: 0 fitted, 2 usage, 3 lme4 missing, 4 no model could be fitted.

args <- commandArgs(trailingOnly = TRUE)
if (length(args) != 2) {
  message("usage: Rscript glmm.R TRIALS.csv OUT_DIR")
  quit(status = 2)
}
if (!requireNamespace("lme4", quietly = TRUE)) {
  message("the R package lme4 is not installed (Debian: r-cran-lme4; scripts/setup installs it)")
  quit(status = 3)
}
suppressPackageStartupMessages(library(lme4))

d <- read.csv(args[1], colClasses = "character")
d$correct <- as.integer(d$correct)
modalities <- c("HAO", "HAV", "AAO", "AAV")
d$modality <- factor(d$modality, levels = modalities[modalities %in% d$modality])
snrs <- unique(d$snr)
db <- suppressWarnings(as.numeric(snrs))
d$snr <- factor(d$snr, levels = c(snrs[is.na(db)], snrs[!is.na(db)][order(-db[!is.na(db)])]))
d$vowel <- factor(d$vowel, levels = sort(unique(d$vowel)))
d$view <- as.integer(substr(as.character(d$modality), 3, 3) == "V")

factors <- c("modality", "snr", "vowel")
factors <- factors[sapply(factors, function(f) nlevels(d[[f]]) > 1)]
fixed <- if (length(factors) > 0) paste(factors, collapse = " * ") else "1"

several <- function(g) length(unique(d[[g]])) > 1
view_varies <- length(unique(d$view)) > 1
term <- function(slope, g) {
  if (!several(g)) return(NULL)
  paste0("(", if (slope && view_varies) "1 + view" else "1", " | ", g, ")")
}
candidates <- list(
  c(term(TRUE, "participant"), term(TRUE, "item")),
  c(term(TRUE, "participant"), term(FALSE, "item")),
  c(term(TRUE, "participant")),
  c(term(FALSE, "participant"), term(FALSE, "item")),
  c(term(FALSE, "participant")))
candidates <- unique(Filter(function(x) length(x) > 0, lapply(candidates, paste, collapse = " + ")))
if (length(candidates) == 0) {
  message("no random effects possible: one participant and one item")
  quit(status = 4)
}

oneline <- function(s) gsub("[\t\r\n]+", " ", s)
attempts <- character(0)
chosen <- NULL
chosen_formula <- NULL
chosen_warnings <- character(0)
for (random in candidates) {
  f <- as.formula(paste("correct ~", fixed, "+", random))
  warns <- character(0)
  fit <- withCallingHandlers(
    tryCatch(suppressMessages(glmer(f, data = d, family = binomial(link = "logit"),
                                    control = glmerControl(optimizer = "bobyqa",
                                                           optCtrl = list(maxfun = 2e5)))),
             error = function(e) e),
    warning = function(w) {
      warns <<- c(warns, conditionMessage(w))
      invokeRestart("muffleWarning")
    })
  if (inherits(fit, "error")) {
    attempts <- c(attempts, paste("attempt", random, "error", oneline(conditionMessage(fit)), sep = "\t"))
    next
  }
  singular <- isSingular(fit)
  status <- if (length(warns) > 0) "warning" else if (singular) "singular" else "converged"
  why <- if (length(warns) > 0) paste(warns, collapse = "; ") else if (singular) "singular fit" else ""
  attempts <- c(attempts, paste("attempt", random, status, oneline(why), sep = "\t"))
  chosen <- fit
  chosen_formula <- paste("correct ~", fixed, "+", random)
  chosen_warnings <- warns
  if (status == "converged") break
}
if (is.null(chosen)) {
  message("lme4 could not fit any of the models: ", oneline(sub("^attempt\t", "", attempts[length(attempts)])))
  quit(status = 4)
}

co <- summary(chosen)$coefficients
num <- function(x) sprintf("%.17g", x)
out <- data.frame(term = rownames(co), estimate = num(co[, 1]), se = num(co[, 2]),
                  z = num(co[, 3]), p = num(co[, 4]))
write.csv(out, file.path(args[2], "fixed.csv"), row.names = FALSE, quote = FALSE)

vc <- as.data.frame(VarCorr(chosen))
info <- c(
  paste("lme4_version", as.character(packageVersion("lme4")), sep = "\t"),
  paste("r_version", paste(R.version$major, R.version$minor, sep = "."), sep = "\t"),
  paste("formula", chosen_formula, sep = "\t"),
  paste("converged", if (grepl("\tconverged\t", attempts[length(attempts)])) "1" else "0", sep = "\t"),
  paste("observations", nobs(chosen), sep = "\t"),
  paste("log_likelihood", num(as.numeric(logLik(chosen))), sep = "\t"),
  paste("aic", num(AIC(chosen)), sep = "\t"),
  attempts,
  paste("random", vc$grp, vc$var1, ifelse(is.na(vc$var2), "", vc$var2), num(vc$vcov), num(vc$sdcor), sep = "\t"),
  if (length(chosen_warnings) > 0) paste("warning", oneline(chosen_warnings), sep = "\t"))
writeLines(info, file.path(args[2], "info.tsv"))
