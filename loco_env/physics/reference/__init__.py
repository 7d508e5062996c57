"""Independent references the compiled physics is tested against (NumPy / SciPy, slow, plain):

| module | what | tested against |
|---|---|---|
| ``multibody`` | the 21-DOF model integrated by SciPy ``solve_ivp`` (``simulate_reference``) | the numba kernel (tests/test_kernel.py) |
| ``motors`` | the induction and DC machines' open-loop ODEs, steady-state torque, closed-loop drive references | ``physics/motors/`` (tests/test_drives.py, ``tools.drive_report``) |
| ``single_axle`` | the thesis' 1/6 single-axle model (§4.1.3, NumPy) | validation cases 3 and 10, F = m a (tests/test_drive_wear_track.py) |

Nothing in the env imports them.
"""
