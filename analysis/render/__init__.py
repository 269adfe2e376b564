"""Render: the computed numbers as Markdown, LaTeX, HTML, figures and animations. Nothing here decides a
number.
"""
