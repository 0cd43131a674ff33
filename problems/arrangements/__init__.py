"""Particle arrangements and their diagnostics (see the modules)."""
