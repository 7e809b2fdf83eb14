/*
 * The closed loop alone, written the way a careful C engineer writes it: the disk drive's
 * plant and compensator as one direct-form-II-transposed filter each, their coefficients
 * computed here from the preset's description (presets/disk-drive.ron), independently of
 * seekbench:
 *
 *   Po(q) = q^2 b0 (1 + 1.822 q + 1.139057 q^2) / (A1(q) A2(q)),  q = z^-1,
 *   Ai(q) = 1 - 2 r cos(wd T) q + r^2 q^2,  r = exp(-zeta w T),  b0: Po(1) = 1,
 *   C(q)  = K (1 - ci q)(1 - cz q)^2 / ((1 - q)(1 - cp q)^2),  c = exp(-2 pi f T),
 *   u = C (r - y) + u_ff.
 *
 * It reads a seekbench trace (--trace nominal --arch pi --td 1), runs its r and u_ff,
 * reports the largest difference from the trace's u and y, then times the loop over
 * 1 M samples (the trace's inputs, held at their last values) and prints samples/s.
 *
 *   cc -O2 -o c_loop benches/c_loop.c -lm && ./c_loop trace.csv
 * (benches/compare_c.sh does both and runs seekbench's own loop benchmark beside it.)
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define FS 15000.0
#define N_TIMED 1000000
#define MAX_TRACE 100000

/* Multiply the polynomial p (degree *n, coefficients of q^0..q^n) by (c0 + c1 q + c2 q^2). */
static void mul(double *p, int *n, double c0, double c1, double c2) {
    double out[16] = {0};
    for (int i = 0; i <= *n; i++) {
        out[i] += c0 * p[i];
        out[i + 1] += c1 * p[i];
        out[i + 2] += c2 * p[i];
    }
    *n += (c2 != 0.0) ? 2 : 1;
    memcpy(p, out, sizeof(double) * (size_t)(*n + 1));
}

static double eval_at_one(const double *p, int n) {
    double s = 0.0;
    for (int i = 0; i <= n; i++) s += p[i];
    return s;
}

/* One DF2T filter: b[0..n], a[0..n] with a[0] = 1, state s[0..n-1]. */
typedef struct {
    int n;
    double b[8], a[8], s[8];
} Df2t;

/* The output before the input is known (b[0] = 0: the plant's delay). */
static inline double df2t_peek(const Df2t *f) { return f->s[0]; }

/* Update with input x and output y (y = b[0] x + s[0]). */
static inline void df2t_update(Df2t *f, double x, double y) {
    for (int i = 0; i < f->n - 1; i++) f->s[i] = f->b[i + 1] * x - f->a[i + 1] * y + f->s[i + 1];
    f->s[f->n - 1] = f->b[f->n] * x - f->a[f->n] * y;
}

static inline double df2t_step(Df2t *f, double x) {
    double y = f->b[0] * x + f->s[0];
    df2t_update(f, x, y);
    return y;
}

static void build(Df2t *plant, Df2t *comp) {
    const double T = 1.0 / FS, tau = 2.0 * M_PI;
    /* Plant. */
    double a[16] = {1.0}, b[16] = {1.0};
    int na = 0, nb = 0;
    const double hz[2] = {90.0, 5000.0}, zeta[2] = {0.30, 0.10};
    for (int m = 0; m < 2; m++) {
        double w = tau * hz[m], r = exp(-zeta[m] * w * T), wd = w * sqrt(1.0 - zeta[m] * zeta[m]);
        mul(a, &na, 1.0, -2.0 * r * cos(wd * T), r * r);
    }
    mul(b, &nb, 1.0, 1.822, 1.139057);
    double b0 = eval_at_one(a, na) / eval_at_one(b, nb);
    memset(plant, 0, sizeof *plant);
    plant->n = na;
    for (int i = 0; i <= na; i++) plant->a[i] = a[i];
    for (int i = 0; i <= nb; i++) plant->b[i + 2] = b0 * b[i]; /* q^2 */
    /* Compensator. */
    double ci = exp(-tau * 60.0 * T), cz = exp(-tau * 693.1 * T), cp = exp(-tau * 4272.0 * T);
    double cn[16] = {277.7}, cd[16] = {1.0};
    int ncn = 0, ncd = 0;
    mul(cn, &ncn, 1.0, -ci, 0.0);
    mul(cn, &ncn, 1.0, -2.0 * cz, cz * cz);
    mul(cd, &ncd, 1.0, -1.0, 0.0);
    mul(cd, &ncd, 1.0, -2.0 * cp, cp * cp);
    memset(comp, 0, sizeof *comp);
    comp->n = ncd;
    for (int i = 0; i <= ncd; i++) comp->a[i] = cd[i];
    for (int i = 0; i <= ncn; i++) comp->b[i] = cn[i];
}

/* The loop: y from the plant's state, e = r - y, u = C e + u_ff, the plant updated. */
static void simulate(Df2t plant, Df2t comp, const double *r, const double *u_ff, double *u,
                     double *y, int n) {
    for (int k = 0; k < n; k++) {
        double yk = df2t_peek(&plant);
        double uk = df2t_step(&comp, r[k] - yk) + u_ff[k];
        df2t_update(&plant, uk, yk);
        y[k] = yk;
        u[k] = uk;
    }
}

/* The same loop with the orders fixed (plant 4, compensator 3) and every coefficient and
 * state in a local: what a hand-tuned loop for this one drive looks like. */
static void simulate_fixed(const Df2t *plant, const Df2t *comp, const double *r,
                           const double *u_ff, double *u, double *y, int n) {
    const double pb2 = plant->b[2], pb3 = plant->b[3], pb4 = plant->b[4];
    const double pa1 = plant->a[1], pa2 = plant->a[2], pa3 = plant->a[3], pa4 = plant->a[4];
    const double cb0 = comp->b[0], cb1 = comp->b[1], cb2 = comp->b[2], cb3 = comp->b[3];
    const double ca1 = comp->a[1], ca2 = comp->a[2], ca3 = comp->a[3];
    double p0 = 0, p1 = 0, p2 = 0, p3 = 0, c0 = 0, c1 = 0, c2 = 0;
    for (int k = 0; k < n; k++) {
        double yk = p0;
        double e = r[k] - yk;
        double v = cb0 * e + c0;
        c0 = cb1 * e - ca1 * v + c1;
        c1 = cb2 * e - ca2 * v + c2;
        c2 = cb3 * e - ca3 * v;
        double uk = v + u_ff[k];
        p0 = -pa1 * yk + p1;
        p1 = pb2 * uk - pa2 * yk + p2;
        p2 = pb3 * uk - pa3 * yk + p3;
        p3 = pb4 * uk - pa4 * yk;
        y[k] = yk;
        u[k] = uk;
    }
}

static double now(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

int main(int argc, char **argv) {
    if (argc < 2) {
        fprintf(stderr, "usage: %s TRACE.csv (seekbench --batch disk-drive --trace nominal --arch pi --td 1)\n", argv[0]);
        return 2;
    }
    FILE *f = fopen(argv[1], "r");
    if (!f) {
        perror(argv[1]);
        return 2;
    }
    static double tr[MAX_TRACE], tu_ff[MAX_TRACE], tu[MAX_TRACE], ty[MAX_TRACE];
    char line[4096];
    int n = 0;
    while (fgets(line, sizeof line, f) && n < MAX_TRACE) {
        double k, t, yd, r, u_ff, u, y;
        if (line[0] == '#' || sscanf(line, "%lf,%lf,%lf,%lf,%lf,%lf,%lf", &k, &t, &yd, &r, &u_ff, &u, &y) != 7) continue;
        tr[n] = r, tu_ff[n] = u_ff, tu[n] = u, ty[n] = y;
        n++;
    }
    fclose(f);
    if (n == 0) {
        fprintf(stderr, "%s: no trace rows (k,t_ms,yd,r,u_ff,u,y)\n", argv[1]);
        return 2;
    }
    Df2t plant, comp;
    build(&plant, &comp);
    double *r = malloc(sizeof(double) * N_TIMED), *u_ff = malloc(sizeof(double) * N_TIMED);
    double *u = malloc(sizeof(double) * N_TIMED), *y = malloc(sizeof(double) * N_TIMED);
    if (!r || !u_ff || !u || !y) return 2;
    for (int k = 0; k < N_TIMED; k++) {
        int j = k < n ? k : n - 1;
        r[k] = tr[j], u_ff[k] = tu_ff[j];
    }
    const char *names[2] = {"generic DF2T", "fixed-order DF2T"};
    for (int variant = 0; variant < 2; variant++) {
        if (variant == 0)
            simulate(plant, comp, r, u_ff, u, y, n);
        else
            simulate_fixed(&plant, &comp, r, u_ff, u, y, n);
        double dy = 0.0, du = 0.0, umax = 0.0;
        for (int k = 0; k < n; k++) {
            dy = fmax(dy, fabs(y[k] - ty[k]));
            du = fmax(du, fabs(u[k] - tu[k]));
            umax = fmax(umax, fabs(tu[k]));
        }
        printf("C loop, %s: matches the trace's %d samples to max |dy| %.2e (move 1), max |du| %.2e (of peak %.4g)\n", names[variant], n, dy, du, umax);
        double best = 1e30, sink = 0.0;
        for (int run = 0; run < 20; run++) {
            double t0 = now();
            if (variant == 0)
                simulate(plant, comp, r, u_ff, u, y, N_TIMED);
            else
                simulate_fixed(&plant, &comp, r, u_ff, u, y, N_TIMED);
            double t1 = now();
            sink += y[N_TIMED - 1];
            if (t1 - t0 < best) best = t1 - t0;
        }
        printf("C loop, %s: %d samples, best of 20: %.3f ms, %.1f M samples/s (y end %.6f)\n", names[variant], N_TIMED, best * 1e3, N_TIMED / best / 1e6, sink / 20.0);
    }
    free(r), free(u_ff), free(u), free(y);
    return 0;
}
