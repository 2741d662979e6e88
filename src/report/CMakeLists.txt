# Reports of designs and runs. For now: the design picture (SVG, plan + oblique view).
baustelle_module(report DEPS baustelle::design fmt::fmt)
