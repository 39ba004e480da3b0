/* The speed yardstick: a minimal FMI 2.0 co-simulation FMU of the GpsIns interface that does
 * only a strapdown on the IMU increments (no filter, no covariance, no GNSS). The master-pattern
 * benchmark (tests/benches/master_pattern.rs) builds it with the C compiler, against a header it
 * writes from the FMU's variable table (value references, YS_* macros), and times it in the
 * same run as gpsins.so; it is never shipped.
 *
 * What it does per step is what any navigation FMU must do at the least: a first-order
 * attitude update (body increment, Earth and transport rates), the velocity update with normal
 * gravity and Coriolis, the position update on the WGS84 radii, and the Euler/degree outputs.
 * Every input is stored (the GNSS ones unused) and every output is a copy from one array. */

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* The generated header: YS_N_VR, YS_VR_IMU[6], YS_VR_INIT[9], YS_VR_NAV[9]. */
#ifndef YS_N_VR
#error "build with -include <generated yardstick_vr.h>"
#endif

typedef void *fmi2Component;
typedef int fmi2Status;
enum { OK = 0, ERROR = 3 };

static const double A = 6378137.0;          /* WGS84 semi-major axis (m) */
static const double E2 = 6.69437999014e-3;  /* first eccentricity squared */
static const double W_IE = 7.292115e-5;     /* Earth rate (rad/s) */
static const double DEG = 57.29577951308232;

typedef struct {
    double v[YS_N_VR]; /* every variable's value, by value reference */
    double lat, lon, h, vel[3], q[4]; /* q: body to NED, scalar first */
} Ys;

static const unsigned IMU[6] = YS_VR_IMU;
static const unsigned INIT[9] = YS_VR_INIT;
static const unsigned NAV[9] = YS_VR_NAV;

static void q_mul(const double a[4], const double b[4], double out[4]) {
    out[0] = a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3];
    out[1] = a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2];
    out[2] = a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1];
    out[3] = a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0];
}

/* The quaternion of rotation vector r. */
static void q_rot(const double r[3], double out[4]) {
    double n = sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
    double s = n > 1e-12 ? sin(0.5 * n) / n : 0.5;
    out[0] = cos(0.5 * n);
    out[1] = s * r[0];
    out[2] = s * r[1];
    out[3] = s * r[2];
}

/* x rotated from body to NED by q. */
static void q_apply(const double q[4], const double x[3], double out[3]) {
    double w = q[0], a = q[1], b = q[2], c = q[3];
    out[0] = (1 - 2 * (b * b + c * c)) * x[0] + 2 * (a * b - w * c) * x[1] + 2 * (a * c + w * b) * x[2];
    out[1] = 2 * (a * b + w * c) * x[0] + (1 - 2 * (a * a + c * c)) * x[1] + 2 * (b * c - w * a) * x[2];
    out[2] = 2 * (a * c - w * b) * x[0] + 2 * (b * c + w * a) * x[1] + (1 - 2 * (a * a + b * b)) * x[2];
}

static void write_outputs(Ys *s) {
    double w = s->q[0], a = s->q[1], b = s->q[2], c = s->q[3];
    double out[9] = {
        s->lat * DEG, s->lon * DEG, s->h, s->vel[0], s->vel[1], s->vel[2],
        atan2(2 * (b * c + w * a), 1 - 2 * (a * a + b * b)) * DEG,
        asin(fmax(-1.0, fmin(1.0, 2 * (w * b - a * c)))) * DEG,
        atan2(2 * (a * b + w * c), 1 - 2 * (b * b + c * c)) * DEG,
    };
    for (int k = 0; k < 9; k++) s->v[NAV[k]] = out[k];
}

fmi2Component fmi2Instantiate(const char *name, int type, const char *guid, const char *res,
                              const void *callbacks, int visible, int logging) {
    (void)name; (void)type; (void)guid; (void)res; (void)callbacks; (void)visible; (void)logging;
    return calloc(1, sizeof(Ys));
}

void fmi2FreeInstance(fmi2Component c) { free(c); }

fmi2Status fmi2SetupExperiment(fmi2Component c, int tol_defined, double tol, double t0, int stop_defined,
                               double stop) {
    (void)c; (void)tol_defined; (void)tol; (void)t0; (void)stop_defined; (void)stop;
    return OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) { (void)c; return OK; }

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    Ys *s = c;
    double e[3];
    s->lat = s->v[INIT[0]] / DEG;
    s->lon = s->v[INIT[1]] / DEG;
    s->h = s->v[INIT[2]];
    for (int k = 0; k < 3; k++) {
        s->vel[k] = s->v[INIT[3 + k]];
        e[k] = s->v[INIT[6 + k]] / DEG;
    }
    /* q = q_yaw q_pitch q_roll */
    double cr = cos(e[0] / 2), sr = sin(e[0] / 2), cp = cos(e[1] / 2), sp = sin(e[1] / 2);
    double cy = cos(e[2] / 2), sy = sin(e[2] / 2);
    s->q[0] = cr * cp * cy + sr * sp * sy;
    s->q[1] = sr * cp * cy - cr * sp * sy;
    s->q[2] = cr * sp * cy + sr * cp * sy;
    s->q[3] = cr * cp * sy - sr * sp * cy;
    write_outputs(s);
    return OK;
}

fmi2Status fmi2Terminate(fmi2Component c) { (void)c; return OK; }
fmi2Status fmi2Reset(fmi2Component c) { (void)c; return OK; }

/* Store n values of any type by value reference (the one bounds check GpsIns also makes). */
#define STORE(c, vr, n, values)                         \
    do {                                                \
        Ys *s_ = (c);                                   \
        for (size_t k_ = 0; k_ < (n); k_++) {           \
            if ((vr)[k_] >= YS_N_VR) return ERROR;      \
            s_->v[(vr)[k_]] = (values)[k_];             \
        }                                               \
        return OK;                                      \
    } while (0)

fmi2Status fmi2SetReal(fmi2Component c, const unsigned *vr, size_t n, const double *v) { STORE(c, vr, n, v); }
fmi2Status fmi2SetInteger(fmi2Component c, const unsigned *vr, size_t n, const int *v) { STORE(c, vr, n, v); }
fmi2Status fmi2SetBoolean(fmi2Component c, const unsigned *vr, size_t n, const int *v) { STORE(c, vr, n, v); }

fmi2Status fmi2GetReal(fmi2Component c, const unsigned *vr, size_t n, double *v) {
    Ys *s = c;
    for (size_t k = 0; k < n; k++) {
        if (vr[k] >= YS_N_VR) return ERROR;
        v[k] = s->v[vr[k]];
    }
    return OK;
}
fmi2Status fmi2GetInteger(fmi2Component c, const unsigned *vr, size_t n, int *v) {
    Ys *s = c;
    for (size_t k = 0; k < n; k++) {
        if (vr[k] >= YS_N_VR) return ERROR;
        v[k] = (int)s->v[vr[k]];
    }
    return OK;
}
fmi2Status fmi2GetBoolean(fmi2Component c, const unsigned *vr, size_t n, int *v) {
    return fmi2GetInteger(c, vr, n, v);
}

fmi2Status fmi2DoStep(fmi2Component c, double t, double dt, int no_prior) {
    Ys *s = c;
    (void)t; (void)no_prior;
    double dth[3], dv[3], dv_n[3], w_in[3], q_n[4], q_b[4], tmp[4];
    for (int k = 0; k < 3; k++) {
        dth[k] = s->v[IMU[k]];
        dv[k] = s->v[IMU[3 + k]];
    }
    double sl = sin(s->lat), cl = cos(s->lat), d = 1 - E2 * sl * sl;
    double rn = A / sqrt(d) + s->h, rm = A * (1 - E2) / (d * sqrt(d)) + s->h;
    double *v = s->vel;
    double w_ie[3] = {W_IE * cl, 0, -W_IE * sl};
    double w_en[3] = {v[1] / rn, -v[0] / rm, -v[1] * sl / cl / rn};
    /* Somigliana normal gravity with a first-order height term. */
    double g = 9.7803253359 * (1 + 1.931852652e-3 * sl * sl) / sqrt(d) * (1 - 2 * s->h / A);
    double w2[3] = {2 * w_ie[0] + w_en[0], 2 * w_ie[1] + w_en[1], 2 * w_ie[2] + w_en[2]};
    q_apply(s->q, dv, dv_n);
    double cor[3] = {w2[1] * v[2] - w2[2] * v[1], w2[2] * v[0] - w2[0] * v[2], w2[0] * v[1] - w2[1] * v[0]};
    for (int k = 0; k < 3; k++) v[k] += dv_n[k] - cor[k] * dt + (k == 2 ? g * dt : 0);
    for (int k = 0; k < 3; k++) w_in[k] = -(w_ie[k] + w_en[k]) * dt;
    q_rot(w_in, q_n);
    q_rot(dth, q_b);
    q_mul(q_n, s->q, tmp);
    q_mul(tmp, q_b, s->q);
    double qn = sqrt(s->q[0] * s->q[0] + s->q[1] * s->q[1] + s->q[2] * s->q[2] + s->q[3] * s->q[3]);
    for (int k = 0; k < 4; k++) s->q[k] /= qn;
    s->lat += v[0] / rm * dt;
    s->lon += v[1] / (rn * cl) * dt;
    s->h -= v[2] * dt;
    write_outputs(s);
    return OK;
}

/* No FMU state (the master-pattern benchmark never asks for it; the test kit resolves these). */
fmi2Status fmi2GetFMUstate(fmi2Component c, void **state) { (void)c; (void)state; return ERROR; }
fmi2Status fmi2SetFMUstate(fmi2Component c, void *state) { (void)c; (void)state; return ERROR; }
fmi2Status fmi2FreeFMUstate(fmi2Component c, void **state) { (void)c; (void)state; return ERROR; }
