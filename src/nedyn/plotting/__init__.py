"""Figures: torques, reaction forces, arm drawings (core), tracking and animation, identification.

Each function returns a matplotlib Figure and never shows it; save with :func:`nedyn.io.save_figure`.
"""
