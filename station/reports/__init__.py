"""Batch comparison and spring characterization reports (HTML with inline SVG, CSV, PDF)."""
