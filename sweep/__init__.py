"""The shell-curvature sweep (issue 16): one family of shells in w2, each checked,
buried, opened and lifted from one shared bed, and summarised in one table.

* :mod:`sweep.shapes` -- the ``sweep:`` settings turned into shapes (case entries);
* :mod:`sweep.check`  -- every shape's mesh measured against its exact profile before any run;
* :mod:`sweep.stage`  -- the Snakemake script running one study stage of one shape;
* :mod:`postprocess.sweep` -- the summary table and the figure.
"""
