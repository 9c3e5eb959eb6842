"""C export of discrete controllers and the processor-in-the-loop wrapper.

:func:`export_c` writes dependency-free C99 (``NAME.h``, ``NAME.c``) computing exactly what
:meth:`dobadrc.design.DiscreteController.step` computes; :func:`load_c_controller` compiles
it with the system's C compiler and returns a :class:`CController` that the sampled-data
reference engine steps in place of the Python controller.
"""

from ._c_source import c_source, check_c_name
from ._export import CController, compile_c, export_c, float_error_bound, load_c_controller
from ._pil import compare_pil, export_loop_controllers, simulate_pil

__all__ = [
    "CController",
    "c_source",
    "check_c_name",
    "compare_pil",
    "compile_c",
    "export_c",
    "export_loop_controllers",
    "float_error_bound",
    "load_c_controller",
    "simulate_pil",
]
