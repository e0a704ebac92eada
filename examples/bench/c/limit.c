/* The speed limit of the benchmark (issue 11): the paper's closed loop (DiffDriveRobot at
 * its start values, circle of radius 2) written as plain C over the FMU's state vector
 * [x, y, theta, phi1', phi2', rho_hat, s, b_x, b_y], one sincos, one sqrt and one atan2 per
 * evaluation, integrated with the same RK4 and the same Dormand-Prince 5(4) rules as the
 * FMU. Compiled twice by scripts/bench (cc -O3 -shared): REAL = double (the limit) and
 * REAL = long double (the tight reference, RK4 at 10 us). Shares no code with the FMU.
 *
 * Every run covers 0..20 s in communication steps of `comm` and writes e_y, e_theta,
 * e_omega, rho_hat at each of the n + 1 points into out[4 (n + 1)]. Returns the number of
 * right-hand-side evaluations, or -1 if the robot reached the centre of curvature. */
#include <tgmath.h>

#ifndef REAL
#define REAL double
#endif
#ifndef NAME
#define NAME(f) f##_double
#endif

typedef REAL real;
enum { N = 9 };

/* the paper's Section 5 robot and controller */
static const real M = 9, J = 0.5, B = 0.5, RW = 0.1, C = 0, K1 = 2, K2 = 2, GAMMA = 2,
                  KV = 5, RADIUS = 2, VREF = 1;

typedef struct {
    real minv[4];
    real coriolis;
} plant;

static plant make_plant(void) {
    real d = M * RW * RW / 4, o = RW * RW * J / (B * B);
    real a = d + o, b = d - o, det = a * a - b * b;
    plant p = {{a / det, -b / det, -b / det, a / det}, M * C * RW * RW * RW / (B * B)};
    return p;
}

/* y' = f(y); the errors e_y, e_theta, e_omega; 0 past the centre of curvature */
static int rhs(const plant *p, const real *s, real *ds, real *err) {
    real v = RW / 2 * (s[3] + s[4]), w = RW / B * (s[3] - s[4]);
    real sn = sin(s[2]), cs = cos(s[2]);
    real rho = sqrt(s[0] * s[0] + s[1] * s[1]);
    real side = s[0] * s[7] + s[1] * s[8] > 0 ? 1 : -1;
    real e_y = RADIUS - side * rho, inv = side / rho, cp = s[0] * inv, sp = s[1] * inv;
    real cos_e = -sp * cs + cp * sn, sin_e = -sp * sn - cp * cs;
    real e_th = atan2(sin_e, cos_e);
    real c_r = 1 / RADIUS, d = 1 - c_r * e_y;
    if (!(d > 0)) return 0;
    real s_dot = v * cos_e / d, omega_r = c_r * s_dot;
    real omega_d = -e_y * v + omega_r - K1 * e_th;
    real v_dot = KV * (VREF - v), e_y_dot = v * sin_e, e_th_dot = w - omega_r;
    real d_dot = -(c_r * e_y_dot);
    real s_ddot = ((v_dot * cos_e - v * sin_e * e_th_dot) * d - v * cos_e * d_dot) / (d * d);
    real omega_d_dot = -(e_y_dot * v + e_y * v_dot) + c_r * s_ddot - K1 * e_th_dot;
    real e_w = w - omega_d, nu = -K2 * e_w + omega_d_dot;
    real u2 = s[5] * nu, u1 = M * RW * v_dot;
    real t1 = (u1 + u2) / 2, t2 = (u1 - u2) / 2;
    real h = p->coriolis * (s[3] - s[4]);
    real f1 = t1 - h * s[4], f2 = t2 + h * s[3];
    ds[0] = v * cs;
    ds[1] = v * sn;
    ds[2] = w;
    ds[3] = p->minv[0] * f1 + p->minv[1] * f2;
    ds[4] = p->minv[2] * f1 + p->minv[3] * f2;
    ds[5] = -GAMMA * e_w * nu;
    ds[6] = s_dot;
    ds[7] = -omega_r * s[8];
    ds[8] = omega_r * s[7];
    if (err) {
        err[0] = e_y;
        err[1] = e_th;
        err[2] = e_w;
    }
    return 1;
}

/* the start of Section 5: e_y = 0.5, e_theta = 0.2, e_omega = 0.1, v = 1, rho_hat = 1 */
static void start(real *s) {
    real e_y = 0.5, e_th = 0.2, v = VREF;
    real th = acos((real)-1) / 2 + e_th;
    real x = RADIUS - e_y, c_r = 1 / RADIUS;
    real omega_r = c_r * v * cos(e_th) / (1 - c_r * e_y);
    real w = -e_y * v + omega_r - K1 * e_th + 0.1;
    real half = B * w / 2;
    real init[N] = {x, 0, th, (v + half) / RW, (v - half) / RW, 1, 0, 1, 0};
    for (int i = 0; i < N; i++) s[i] = init[i];
}

static void record(const plant *p, const real *s, double *out) {
    real ds[N], e[3];
    rhs(p, s, ds, e);
    out[0] = (double)e[0];
    out[1] = (double)e[1];
    out[2] = (double)e[2];
    out[3] = (double)s[5];
}

/* RK4 in equal substeps of at most h per communication step */
long NAME(limit_rk4)(double comm, double h, double *out) {
    plant p = make_plant();
    real s[N], k1[N], k2[N], k3[N], k4[N], y[N];
    start(s);
    long n = lround(20.0 / comm), evals = 0;
    long sub = (long)ceil(comm / h * (1 - 1e-12));
    if (sub < 1) sub = 1;
    real dt = (real)comm / sub;
    record(&p, s, out);
    for (long i = 0; i < n; i++) {
        for (long j = 0; j < sub; j++) {
            if (!rhs(&p, s, k1, 0)) return -1;
            for (int q = 0; q < N; q++) y[q] = s[q] + dt / 2 * k1[q];
            if (!rhs(&p, y, k2, 0)) return -1;
            for (int q = 0; q < N; q++) y[q] = s[q] + dt / 2 * k2[q];
            if (!rhs(&p, y, k3, 0)) return -1;
            for (int q = 0; q < N; q++) y[q] = s[q] + dt * k3[q];
            if (!rhs(&p, y, k4, 0)) return -1;
            for (int q = 0; q < N; q++) s[q] += dt / 6 * (k1[q] + 2 * (k2[q] + k3[q]) + k4[q]);
            evals += 4;
        }
        record(&p, s, out + 4 * (i + 1));
    }
    return evals;
}

/* Dormand-Prince 5(4), FSAL, scipy's step-size rules, steps ending on every
 * communication point, the step size carried from one communication step to the next */
long NAME(limit_dp5)(double comm, double tol, double *out) {
    static const real a21 = 1.0 / 5, a31 = 3.0 / 40, a32 = 9.0 / 40, a41 = 44.0 / 45,
                      a42 = -56.0 / 15, a43 = 32.0 / 9, a51 = 19372.0 / 6561,
                      a52 = -25360.0 / 2187, a53 = 64448.0 / 6561, a54 = -212.0 / 729,
                      a61 = 9017.0 / 3168, a62 = -355.0 / 33, a63 = 46732.0 / 5247,
                      a64 = 49.0 / 176, a65 = -5103.0 / 18656, b1 = 35.0 / 384,
                      b3 = 500.0 / 1113, b4 = 125.0 / 192, b5 = -2187.0 / 6784, b6 = 11.0 / 84,
                      e1 = 71.0 / 57600, e3 = -71.0 / 16695, e4 = 71.0 / 1920,
                      e5 = -17253.0 / 339200, e6 = 22.0 / 525, e7 = -1.0 / 40;
    plant p = make_plant();
    real s[N], k1[N], k2[N], k3[N], k4[N], k5[N], k6[N], k7[N], y[N], yn[N];
    start(s);
    long n = lround(20.0 / comm), evals = 1;
    rhs(&p, s, k1, 0);
    real h = 0.01; /* a fair first guess; the FMU estimates its own with one evaluation */
    record(&p, s, out);
    for (long i = 0; i < n; i++) {
        real t = 0, span = comm;
        int rejected = 0;
        for (;;) {
            int last = h >= span - t;
            real dt = last ? span - t : h;
            int ok = 1;
#define STAGE(k, expr)                                       \
    for (int q = 0; q < N; q++) y[q] = s[q] + dt * (expr);   \
    ok = ok && rhs(&p, y, k, 0);
            STAGE(k2, a21 * k1[q])
            STAGE(k3, a31 * k1[q] + a32 * k2[q])
            STAGE(k4, a41 * k1[q] + a42 * k2[q] + a43 * k3[q])
            STAGE(k5, a51 * k1[q] + a52 * k2[q] + a53 * k3[q] + a54 * k4[q])
            STAGE(k6, a61 * k1[q] + a62 * k2[q] + a63 * k3[q] + a64 * k4[q] + a65 * k5[q])
            for (int q = 0; q < N; q++)
                yn[q] = s[q] + dt * (b1 * k1[q] + b3 * k3[q] + b4 * k4[q] + b5 * k5[q] +
                                     b6 * k6[q]);
            ok = ok && rhs(&p, yn, k7, 0);
            evals += 6;
            real norm = INFINITY;
            if (ok) {
                real sum = 0;
                for (int q = 0; q < N; q++) {
                    real e = dt * (e1 * k1[q] + e3 * k3[q] + e4 * k4[q] + e5 * k5[q] +
                                   e6 * k6[q] + e7 * k7[q]);
                    real big = fabs(s[q]) > fabs(yn[q]) ? fabs(s[q]) : fabs(yn[q]);
                    real z = e / (tol * (1 + big));
                    sum += z * z;
                }
                norm = sqrt(sum / N);
            }
            if (norm < 1) {
                real f = norm == 0 ? 10 : 0.9 * pow(norm, (real)-0.2);
                if (f > 10) f = 10;
                if (rejected && f > 1) f = 1;
                real next = dt * f;
                if (last && next < h) next = h;
                for (int q = 0; q < N; q++) {
                    s[q] = yn[q];
                    k1[q] = k7[q];
                }
                t += dt;
                h = next;
                rejected = 0;
                if (last) break;
            } else {
                real f = isfinite(norm) ? 0.9 * pow(norm, (real)-0.2) : 0.25;
                h = dt * (f > 0.2 ? f : 0.2);
                rejected = 1;
                if (h < 1e-12 * span) return -1;
            }
        }
        record(&p, s, out + 4 * (i + 1));
    }
    return evals;
}
