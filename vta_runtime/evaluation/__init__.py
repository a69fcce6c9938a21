"""Evaluation: how well the robot understands, scored by command acceptance (the speech-to-intent benchmark
convention). `scoring` scores parses and labelled text cases (`vta eval-text`); `audio` runs labelled audio
files through the hearing and the dialog as the live pipeline does (`vta eval`). Above hearing/ and
understanding/, which import nothing of it."""
from .audio import (CLEAN, LOSSES, EvalError, EvalSettings, bias_for, evaluate_audio, is_benchmark_domain,
                    load_labels, parse_snrs, plot_report, print_table, run_eval, utterance_audio)
from .scoring import CasesError, eval_text, evaluate_cases, load_cases, mix_at_snr, percentile, score_case

__all__ = ["CLEAN", "LOSSES", "EvalError", "EvalSettings", "bias_for", "evaluate_audio", "is_benchmark_domain",
           "load_labels", "parse_snrs", "plot_report", "print_table", "run_eval", "utterance_audio", "CasesError",
           "eval_text", "evaluate_cases", "load_cases", "mix_at_snr", "percentile", "score_case"]
