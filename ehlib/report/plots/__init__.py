"""The book's figures, by topic: paper-style figures that the chapters call in one line.

SI inside ehlib, micrometres and millimetres only on the axes drawn here; no titles baked into
the figures (the book's captions carry them). Every figure function is named here and loaded
with its topic's module when first used (the command line draws a reproduction's figures
without loading those of the rig's description).
"""
import importlib

#: The figure functions and constants by the module of their topic.
TOPICS = {
    "appearance": ("UM", "MM", "MIN_FONT_PT", "PNG_WIDTH_IN", "FIGURE_WIDTH_IN", "DPI",
                   "SMALLEST_TEXT_KEY", "style", "drawn_text_sizes", "png_bytes", "png_facts",
                   "figure", "wrap", "legend_above", "legend_right", "legend_below", "legend_top",
                   "set_title",),
    "legibility": ("legibility_problems",),
    "system": ("block_diagram", "control_ss", "bode", "nominal_response", "iteration_illustration",
               "learning_gain_plot", "chamber_pressures",),
    "identification": ("prediction_errors", "robust_range", "periodic_coefficients",
                       "structure_choice", "relinearisation",),
    "iterations": ("iteration_result", "result_title", "full_reference_errors",
                   "full_reference_errors_by_design", "scaling_rms", "scaling_over_seeds",
                   "error_by_iteration",
                   "learning_result", "learning_curve", "reproduction_figures",),
    "study_figures": ("order_map", "band_tradeoff", "claims_matrix", "diagnosis_ladder",
                      "choices_heatmap", "decides_scatter", "DIRECTION_COLOURS", "SIZE_MARKS",),
    "machine": ("coefficients_against_truth", "identification_error_grid",
                "convergence_against_prediction", "closed_loop_errors", "learning_trials",),
}
#: Where each public name lives.
HOME = {name: topic for topic, names in TOPICS.items() for name in names}
__all__ = list(HOME)


def __getattr__(name):
    if name in HOME:
        value = getattr(importlib.import_module(f"{__name__}.{HOME[name]}"), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(HOME))
