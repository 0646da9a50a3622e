"""Training data: sweeps of full-order runs (coupled landings and component runs) into datasets."""
