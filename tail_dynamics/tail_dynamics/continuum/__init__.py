"""Continuum (cable- and rod-driven) robot models, chapter 4."""
