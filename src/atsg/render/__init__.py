"""Renderers: pure functions from a built :class:`~atsg.model.Atsg` (or a plan) to an output's text or bytes.

    graphviz.draw      the ATSG drawn as SVG or PNG (Graphviz ``dot`` through pygraphviz);
                       graphviz.drawings lays out once for both, graphviz.dot_source gives the DOT text
    tables             the paper's Table II and Table III as rich tables, for the terminal
    markdown.report    ``report.md``: verdict, units, both tables, warnings and every correction
    overlay, gantt     detection overlays on the instruction images; the robot plan's Gantt chart

None of them touches a file: the CLI decides what to write, and where.
"""
