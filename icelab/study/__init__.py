"""The reproduction study: every claim over seeds and over the readings the paper leaves open, and the
tracking-vs-effort frontier of claims 1 and 2 (icelab.study.run.run_study; `icelab paper --study`)."""
