"""Rendering only (figures, HTML): turns plain data into SVG/HTML; computes nothing.

This package never imports the simulator, the search or sympy.
"""
