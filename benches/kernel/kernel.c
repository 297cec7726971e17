/* The factorised kernel of one closed-loop RK4 step, in plain C: only the
 * networks and their laws, the O(N) arithmetic of a step, for the
 * comparison in BENCHMARKS.md ("The RK4 step against the C kernel").
 *
 * Per stage, as heli's evaluation does them (benches/core.rs runs both):
 * - the observer's network (16) on x_hat, a 4^4 tensor grid: 16 libm
 *   exponentials, two 4 x 4 outer products, one 16 x 16 outer product;
 * - W^T S(x_hat) of (26), two dot products of 256;
 * - the controller's network (51) on X, a 2^8 grid: 16 exponentials, two
 *   outer products of four factors, one 16 x 16;
 * - W3^T S(X) of (51);
 * - the leaky-gradient laws (34)-(35) and (57), 4 x 256 rates;
 * then the RK4 combinations of the 1024 weights (three stage points and
 * the update). The small vectors (x_hat, X, the errors) are held fixed:
 * everything else an evaluation does (the plant, the observer's and the
 * backstepping's two-vectors, the actuator) is the closed loop's overhead
 * that the comparison measures. */
#include <math.h>
#include <stddef.h>

#define N 256
#define L_OBS 4
#define L_CTRL 2

typedef struct {
    double w_obs[2 * N], w3[2 * N];
} weights;

static double levels_obs[4][L_OBS], levels_ctrl[8][L_CTRL];
static double inv_w2_obs, inv_w2_ctrl;

/* out = a (x) b, row-major: out[r nb + c] = a[r] b[c]. */
static void outer(const double *a, size_t na, const double *b, size_t nb, double *out) {
    for (size_t r = 0; r < na; r++)
        for (size_t c = 0; c < nb; c++) out[r * nb + c] = a[r] * b[c];
}

/* S on a tensor grid of I inputs and L levels (I L exponentials). */
static void grid_eval(const double *x, size_t inputs, size_t levels, const double *values, double inv_w2,
                      double *s) {
    double f[8][4], first[16], second[16], tmp[16];
    for (size_t k = 0; k < inputs; k++)
        for (size_t j = 0; j < levels; j++) {
            double d = x[k] - values[k * levels + j];
            f[k][j] = exp(-d * d * inv_w2);
        }
    size_t half = inputs / 2, n = levels;
    double *halves[2] = {first, second};
    for (int h = 0; h < 2; h++) {
        double *out = halves[h];
        for (size_t j = 0; j < levels; j++) out[j] = f[h * half][j];
        n = levels;
        for (size_t k = 1; k < half; k++) {
            outer(out, n, f[h * half + k], levels, tmp);
            n *= levels;
            for (size_t j = 0; j < n; j++) out[j] = tmp[j];
        }
    }
    outer(first, n, second, n, s);
}

/* a . b with eight running sums (so that it vectorises without reassociation). */
static double dot(const double *a, const double *b) {
    double acc[8] = {0};
    for (size_t i = 0; i < N; i += 8)
        for (int k = 0; k < 8; k++) acc[k] += a[i + k] * b[i + k];
    return ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7]));
}

/* dW_j = gain (S e_j - leak W_j), per column. */
static void leaky(const double *s, const double e[2], double gain, double leak, const double *w, double *dw) {
    for (int j = 0; j < 2; j++)
        for (size_t i = 0; i < N; i++) dw[j * N + i] = gain * (s[i] * e[j] - leak * w[j * N + i]);
}

static double sink;

/* One stage: both networks at fixed inputs, their outputs, the weights' rates. */
static void stage(const weights *w, weights *dw) {
    static const double x_hat[4] = {0.1, -0.05, 0.2, 0.1};
    static const double xn[8] = {0.1, -0.05, 0.2, 0.1, 0.1, -0.05, 0.2, 0.1};
    double s_obs[N], s_ctrl[N];
    grid_eval(x_hat, 4, L_OBS, &levels_obs[0][0], inv_w2_obs, s_obs);
    double a0 = dot(w->w_obs, s_obs), a1 = dot(w->w_obs + N, s_obs);
    grid_eval(xn, 8, L_CTRL, &levels_ctrl[0][0], inv_w2_ctrl, s_ctrl);
    double b0 = dot(w->w3, s_ctrl), b1 = dot(w->w3 + N, s_ctrl);
    double e[2] = {1e-3 + 1e-9 * a0, -2e-3 + 1e-9 * a1}, z2[2] = {1e-3 + 1e-9 * b0, 2e-3 + 1e-9 * b1};
    leaky(s_obs, e, 20.0, 1e-3, w->w_obs, dw->w_obs);
    leaky(s_ctrl, z2, 10.0, 1e-3, w->w3, dw->w3);
    sink += a0 + b1;
}

static void axpy(double *y, const double *a, double h, const double *k, size_t n) {
    for (size_t i = 0; i < n; i++) y[i] = a[i] + h * k[i];
}

static weights y, k[4], tmp;

void heli_kernel_init(void) {
    for (int k_ = 0; k_ < 4; k_++)
        for (int j = 0; j < L_OBS; j++) levels_obs[k_][j] = -0.4 + 0.8 * j / (L_OBS - 1);
    for (int k_ = 0; k_ < 8; k_++)
        for (int j = 0; j < L_CTRL; j++) levels_ctrl[k_][j] = -0.2 + 0.4 * j / (L_CTRL - 1);
    inv_w2_obs = 1.0 / (0.4 * 0.4);
    inv_w2_ctrl = 1.0 / (0.7 * 0.7);
    for (size_t i = 0; i < 2 * N; i++) {
        y.w_obs[i] = 1e-3 * (double)i;
        y.w3[i] = -1e-3 * (double)i;
    }
}

/* `steps` RK4 steps of h over the weights; returns a checksum. */
double heli_kernel_rk4_steps(unsigned long steps, double h) {
    const size_t m = 4 * N;
    double *yv = (double *)&y, *tv = (double *)&tmp;
    for (unsigned long n = 0; n < steps; n++) {
        stage(&y, &k[0]);
        axpy(tv, yv, 0.5 * h, (double *)&k[0], m);
        stage(&tmp, &k[1]);
        axpy(tv, yv, 0.5 * h, (double *)&k[1], m);
        stage(&tmp, &k[2]);
        axpy(tv, yv, h, (double *)&k[2], m);
        stage(&tmp, &k[3]);
        const double a = h / 6.0, b = h / 3.0;
        const double *k0 = (double *)&k[0], *k1 = (double *)&k[1], *k2 = (double *)&k[2], *k3 = (double *)&k[3];
        for (size_t i = 0; i < m; i++) yv[i] += a * (k0[i] + k3[i]) + b * (k1[i] + k2[i]);
    }
    return sink + y.w_obs[0] + y.w3[2 * N - 1];
}

/* This thread's CPU time in seconds: the bench's clock on a shared machine. */
#include <time.h>
double heli_thread_cpu_seconds(void) {
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}
