"""Reliability: fuzzing the decoders of outside bytes, fault injection with real processes, the soak."""
