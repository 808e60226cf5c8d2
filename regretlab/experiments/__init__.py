"""The experiments of Section 10 ("Empirical Evaluation"): environments, supervisors, experiment
definitions (Fig. 1–4, α curves, the force sweep), sweeps on joblib / Dask, and the CLI hooks."""
