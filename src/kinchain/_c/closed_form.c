/* Closed-form IK of the lecture and the minibot-7R report, every branch, over batches
 * (kinchain.ik.analytic validates the input and explains unreachable targets; the formulas
 * are in its docstrings).
 * Unreachable targets give NaN joints and ok = False. The targets are taken LANES at a time,
 * with the branch-free atan2 of chain.h, so that the loops vectorise. The planar elbow comes
 * from a half-angle formula (planar_lanes); the sine and cosine of the leg's knee angle from
 * its cosine, clamped to [-1, 1] within the slack. */
#include "closed_form.h"

#define SINGULAR 1e-13   /* |sin theta| below which ZYZ Euler angles are singular */

CLONES void planar_2r_batch(const double *x, const double *y, double l1, double l2, ptrdiff_t N,
                            double *out, Flag *reach)
{
#define PLANAR(W) planar_lanes(x + k, y + k, l1, l2, W, out + 4 * k, reach + k)
    BY_LANES(N, PLANAR)
#undef PLANAR
}

/* W targets of quadruped_leg into out (W, 2, 3) and reach (W,). */
INLINE void leg_lanes(const double *restrict p, double l1, double l2, double l3, double hip,
                      int W, double *restrict out, Flag *restrict reach)
{
    double t1[LANES], t2[2][LANES], t3[2][LANES], ok[LANES], f[3][LANES];
    for (int b = 0; b < W; b++) /* the lecture's (x4, y4, z4) = -p, lane-major */
        for (int j = 0; j < 3; j++) f[j][b] = -p[3 * b + j];
    for (int b = 0; b < W; b++) {
        const double x = f[0][b], y = f[1][b], z = f[2][b];
        const double rho2 = x * x + y * y - l1 * l1;
        const double D0 = (x * x + y * y + z * z - l1 * l1 - l2 * l2 - l3 * l3) / (2 * l2 * l3);
        ok[b] = rho2 >= -SLACK * l1 * l1 && fabs(D0) <= 1 + SLACK ? 1.0 : 0.0;
        const double D = ok[b] != 0.0 ? (D0 < -1.0 ? -1.0 : D0 > 1.0 ? 1.0 : D0) : NAN;
        const double rho = hip * sqrt(nonnegative(rho2));
        const double s3 = sqrt((1.0 - D) * (1.0 + D)); /* theta3 = atan2(+-s3, D) */
        t1[b] = wrap_angle(-poly_atan2(-y, x) - poly_atan2(rho, -l1));
        const double lean = poly_atan2(z, rho);
        t3[0][b] = poly_atan2(s3, D);
        t3[1][b] = poly_atan2(-s3, D);
        t2[0][b] = wrap_angle(lean - poly_atan2(l3 * s3, l2 + l3 * D));
        t2[1][b] = wrap_angle(lean - poly_atan2(-(l3 * s3), l2 + l3 * D));
    }
    for (int b = 0; b < W; b++) {
        reach[b] = ok[b] != 0.0;
        for (int k = 0; k < 2; k++) {
            out[6 * b + 3 * k] = t1[b];
            out[6 * b + 3 * k + 1] = t2[k][b];
            out[6 * b + 3 * k + 2] = t3[k][b];
        }
    }
}

CLONES void quadruped_leg_batch(const double *p, double l1, double l2, double l3, double hip,
                                ptrdiff_t N, double *out, Flag *reach)
{
#define LEG(W) leg_lanes(p + 3 * k, l1, l2, l3, hip, W, out + 6 * k, reach + k)
    BY_LANES(N, LEG)
#undef LEG
}

/* W matrices of euler_zyz into out (W, 2, 3). */
INLINE void euler_lanes(const double *R, int W, double *out)
{
    double phi[LANES], theta[LANES], psi[LANES], phi1[LANES], theta1[LANES], psi1[LANES];
    double m[9][LANES]; /* lane-major copy: the compute loop below reads with unit stride */
    for (int b = 0; b < W; b++)
        for (int j = 0; j < 9; j++) m[j][b] = R[9 * b + j];
    for (int b = 0; b < W; b++) {
        const double r11 = m[0][b], r12 = m[1][b], r13 = m[2][b], r21 = m[3][b], r22 = m[4][b];
        const double r23 = m[5][b], r31 = m[6][b], r32 = m[7][b], r33 = m[8][b];
        const double s = sqrt(0.5 * (r13 * r13 + r23 * r23 + r31 * r31 + r32 * r32));
        const double total = poly_atan2(r21 - r12, r11 + r22); /* phi + psi */
        const double diff = poly_atan2(-(r12 + r21), r22 - r11); /* phi - psi */
        const int upper = r33 >= 0.0, singular = s < SINGULAR;
        const double ph = poly_atan2(r23, r13);
        phi[b] = singular ? (upper ? total : diff) : ph;
        theta[b] = singular ? (upper ? 0.0 : PI_HI) : poly_atan2(s, r33);
        psi[b] = singular ? 0.0 : wrap_angle(upper ? total - ph : ph - diff);
        /* the second branch, equal to the first at the singularity */
        phi1[b] = singular ? phi[b] : wrap_angle(phi[b] + PI_HI);
        theta1[b] = singular ? theta[b] : -theta[b];
        psi1[b] = singular ? psi[b] : wrap_angle(psi[b] + PI_HI);
    }
    for (int b = 0; b < W; b++) {
        double *o = out + 6 * b;
        o[0] = phi[b];
        o[1] = theta[b];
        o[2] = psi[b];
        o[3] = phi1[b];
        o[4] = theta1[b];
        o[5] = psi1[b];
    }
}

/* both ZYZ solutions (phi, theta, psi) of each R, see
 * kinchain.rotations.euler_zyz_from_matrix for the branches and the singular case */
CLONES void euler_zyz_batch(const double *R, ptrdiff_t N, double *out)
{
#define EULER(W) euler_lanes(R + 9 * k, W, out + 6 * k)
    BY_LANES(N, EULER)
#undef EULER
}
