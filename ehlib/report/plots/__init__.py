"""The book's figures, by topic: paper-style figures that the chapters call in one line.

SI inside ehlib, micrometres and millimetres only on the axes drawn here; no titles baked into
the figures (the book's captions carry them). Every figure function is named here.
"""
from .style import (UM, MM, MIN_FONT_PT, PNG_WIDTH_IN, FIGURE_WIDTH_IN, DPI, SMALLEST_TEXT_KEY,
                    style, drawn_text_sizes, png_bytes, png_facts, figure, wrap, legend_above,
                    legend_right, legend_below, legend_top, set_title)
from .legibility import legibility_problems
from .system import (block_diagram, control_ss, bode, nominal_response, iteration_illustration,
                     learning_gain_plot, chamber_pressures)
from .identification import (prediction_errors, robust_range, periodic_coefficients,
                             structure_choice, relinearisation)
from .iterations import (iteration_result, result_title, full_reference_errors,
                         full_reference_errors_by_design, scaling_rms, error_by_iteration,
                         learning_result, learning_curve, reproduction_figures)
from .study_figures import order_map, band_tradeoff
from .machine import (coefficients_against_truth, identification_error_grid,
                      convergence_against_prediction, closed_loop_errors, learning_trials)

__all__ = ["UM", "MM", "MIN_FONT_PT", "PNG_WIDTH_IN", "FIGURE_WIDTH_IN", "DPI",
           "SMALLEST_TEXT_KEY", "style", "drawn_text_sizes", "png_bytes", "png_facts", "figure",
           "wrap", "legend_above", "legend_right", "legend_below", "legend_top", "set_title",
           "legibility_problems", "block_diagram", "control_ss", "bode", "nominal_response",
           "iteration_illustration", "learning_gain_plot", "chamber_pressures",
           "prediction_errors", "robust_range", "periodic_coefficients", "structure_choice",
           "relinearisation", "iteration_result", "result_title", "full_reference_errors",
           "full_reference_errors_by_design", "scaling_rms", "error_by_iteration",
           "learning_result", "learning_curve", "reproduction_figures", "order_map",
           "band_tradeoff", "coefficients_against_truth", "identification_error_grid",
           "convergence_against_prediction", "closed_loop_errors", "learning_trials"]
