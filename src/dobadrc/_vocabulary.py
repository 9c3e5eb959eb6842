"""The names of the schemes and discretisations, written once; the library and the command
line read them from here (no numpy: the command line builds its parser before anything heavy
is imported)."""

#: every controller scheme: ROESO-ADRC (eq 3, 7, 10), DOB+ADRC (eq 13-15), the full-order
#: linear ADRC and the filtered PID baselines, and the GPI-observer ADRC (by name: extension
#: degree 2, ramp disturbances; any degree as a GPIADRC object)
SCHEMES = ("roeso_adrc", "dob_adrc", "leso_adrc", "pid", "gpi_adrc")
#: the schemes the comparison study runs by default (a ``[compare] schemes`` list adds
#: ``gpi_adrc``, whose order n + 2 observer the crane's fourth-order loop cannot discretise
#: in double precision at its tuning)
COMPARED_SCHEMES = ("roeso_adrc", "dob_adrc", "leso_adrc", "pid")
#: the paper's two schemes (its crane experiment compares them)
PAPER_SCHEMES = ("roeso_adrc", "dob_adrc")
#: the schemes with a direct z-domain design
DIRECT_SCHEMES = ("roeso_adrc", "dob_adrc", "leso_adrc")
#: every discretisation of a sampled-data controller
DISCRETIZATIONS = ("zoh", "tustin", "euler", "direct")
#: the discretisations that emulate a continuous design
EMULATIONS = ("zoh", "tustin", "euler")
#: the default discretisation (closest to the continuous design on the crane)
DEFAULT_DISCRETIZATION = "tustin"
#: the compiled engine's integration methods: Dormand-Prince 5(4) and DOP853 (order 8)
METHODS = ("dopri5", "dop853")
