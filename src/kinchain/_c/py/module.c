/* The extension module kinchain._ckernels: its functions, their Python names and
 * docstrings (their contract: kinchain/_ckernels.pyi), and the constants of each family. */
#define KINCHAIN_MODULE_C
#include "bindings.h"

static PyMethodDef methods[] = {
    {"fk", (PyCFunction)(void (*)(void))py_fk, METH_FASTCALL,
     "fk(params, q (..., n)[, out]) -> (..., 4, 4) (into out if given), or None unless q is "
     "finite C-contiguous float64"},
    {"frames", (PyCFunction)(void (*)(void))py_frames, METH_FASTCALL,
     "frames(params, q (..., n)) -> (..., n + 1, 4, 4), or None (see fk)"},
    {"jacobian", (PyCFunction)(void (*)(void))py_jacobian, METH_FASTCALL,
     "jacobian(params, q (..., n)[, link, point (3,), local]) -> (..., 6, n), or None"},
    {"jacobian_dot", (PyCFunction)(void (*)(void))py_jacobian_dot, METH_FASTCALL,
     "jacobian_dot(params, q (..., n), qd (..., n)) -> the end effector's dJ/dt (..., 6, n), "
     "or None unless q and qd are finite C-contiguous float64 of one shape"},
    {"hessian", (PyCFunction)(void (*)(void))py_hessian, METH_FASTCALL,
     "hessian(params, q (..., n)) -> the end effector's dJ/dq_k (..., n, 6, n), or None"},
    {"manipulability_gradient", (PyCFunction)(void (*)(void))py_manipulability_gradient,
     METH_FASTCALL,
     "manipulability_gradient(params, q (..., n)) -> d sqrt(det(J J^T))/dq (..., n) (J^T J "
     "for n < 6; 0 at a singularity), or None"},
    {"rotation_defects", (PyCFunction)(void (*)(void))py_rotation_defects, METH_FASTCALL,
     "rotation_defects(T (N, m, m)[, tol]) -> (N, 2): [max |R^T R - I|, det R] of each 3x3 "
     "block; with tol, None if every block passes"},
    {"rigid_defects", (PyCFunction)(void (*)(void))py_rigid_defects, METH_FASTCALL,
     "rigid_defects(T (N, 4, 4)[, tol]) -> (N, 3): rotation defects and max |last row - e4|; "
     "with tol, None if every transform passes"},
    {"threads", py_threads, METH_NOARGS,
     "threads() -> the number of threads of large batches (KINCHAIN_NUM_THREADS or "
     "OMP_NUM_THREADS, else the processors online)"},
    {"set_threads", py_set_threads, METH_O, "set_threads(n): use n threads from now on"},
    {"planar_2r", (PyCFunction)(void (*)(void))py_planar_2r, METH_FASTCALL,
     "planar_2r(x (N,), y (N,), l1, l2) -> (both branches (N, 2, 2), reachable (N,))"},
    {"quadruped_leg", (PyCFunction)(void (*)(void))py_quadruped_leg, METH_FASTCALL,
     "quadruped_leg(p (N, 3), l1, l2, l3, hip) -> (both branches (N, 2, 3), reachable (N,))"},
    {"leg_branches", (PyCFunction)(void (*)(void))py_leg_branches, METH_FASTCALL,
     "leg_branches(leg (LEG_NC,), p (N, 3)) -> the 4 branches (N, 4, 3) of a 3-joint leg"},
    {"tree_fk", (PyCFunction)(void (*)(void))py_tree_fk, METH_FASTCALL,
     "tree_fk(tparams, q (..., dof)[, out]) -> (..., K, 4, 4) (into out if given), or None "
     "unless q is finite C-contiguous float64"},
    {"tree_legs", (PyCFunction)(void (*)(void))py_tree_legs, METH_FASTCALL,
     "tree_legs(tparams, legs, targets, q0, lower, upper, tol) -> (q, branches, status, "
     "position_error); see leg.c"},
    {"euler_zyz", py_euler_zyz, METH_O, "euler_zyz(R (N, 3, 3)) -> both solutions (N, 2, 3)"},
    {"check_branches", (PyCFunction)(void (*)(void))py_check_branches, METH_FASTCALL,
     "check_branches(params, box, raw (N, B, n), poses, weights, q0, tol_p, tol_r) -> "
     "(branches fitted into the limits, hits, inside, q, status, position_error, "
     "rotation_error); see branches.c"},
    {"ik_solve", (PyCFunction)(void (*)(void))py_ik_solve, METH_FASTCALL,
     "ik_solve(params, box, reach, targets, weights, q0s, opts, posture, seed, first, last, "
     "deadline, cancel, streams) -> (q, status, iterations, position_error, rotation_error, "
     "E); see ik.c"},
    {"ik_targets", (PyCFunction)(void (*)(void))py_ik_targets, METH_FASTCALL,
     "ik_targets(T (..., 4, 4), tol, max_abs) -> (N, 4, 4) copy with an exact last row, or "
     "None unless every pose is finite, rigid within tol and within +-max_abs; see ik.c"},
    {"six_r_branches", (PyCFunction)(void (*)(void))py_six_r_branches, METH_FASTCALL,
     "six_r_branches(geometry, params, poses (N, 4, 4)) -> every exact branch (N, 8, 6), NaN "
     "where none; see six_r.c"},
    {"six_r_solve", (PyCFunction)(void (*)(void))py_six_r_solve, METH_FASTCALL,
     "six_r_solve(geometry, params, poses, q0s, box, weights, tol_position, tol_rotation, "
     "only_hits, batch) -> (q "
     "(*batch, 8, 6), hits (*batch, 8), inside (*batch, 8), count (*batch), errors); see six_r.c"},
    {"srs_branches", (PyCFunction)(void (*)(void))py_srs_branches, METH_FASTCALL,
     "srs_branches(geometry, params, poses (N, 4, 4), psi (N, K)) -> (every exact branch "
     "(N, 8 K, 7), NaN where none; singular (N,)); see srs.c"},
    {"srs_arm_angle", (PyCFunction)(void (*)(void))py_srs_arm_angle, METH_FASTCALL,
     "srs_arm_angle(geometry, params, q (N, 7)) -> the arm angle (N,), NaN where undefined; "
     "see srs.c"},
    {"search_1d_branches", (PyCFunction)(void (*)(void))py_search_1d_branches, METH_FASTCALL,
     "search_1d_branches(geometry, params, poses (N, 4, 4)) -> every branch found by the 1-D "
     "search (N, 16, 6), exact, NaN-padded; see search_1d.c"},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT,
    .m_name = "_ckernels",
    .m_doc = "Compiled kinematics of kinchain's chain model: FK, frames, Jacobians and IK.",
    .m_size = -1,
    .m_methods = methods,
};

PyMODINIT_FUNC PyInit__ckernels(void)
{
    import_array();
    PyObject *m = PyModule_Create(&module);
    if (!m) return NULL;
    if (chain_constants(m) || ik_constants(m) || leg_constants(m) || six_r_constants(m) ||
        srs_constants(m) || search_1d_constants(m)) {
        Py_DECREF(m);
        return NULL;
    }
    return m;
}
