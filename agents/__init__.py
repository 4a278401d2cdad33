"""Baseline controllers and policy adapters (coming)."""
