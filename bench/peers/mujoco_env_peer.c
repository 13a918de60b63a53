/* MuJoCo peer of mimic's env_bench: steps the original Gymnasium XML models
 * (tests/testdata/golden/models) with Debian's libmujoco-dev exactly as env_bench steps mimic's
 * envs, and prints one line "env_step/<env>/<n_envs> <env steps per second>" per benchmark.
 *
 * One iteration = one step of all n_envs envs (separate mjData each, single thread) on uniform
 * random actions (Reacher in [-1, 1], InvertedPendulum in [-0.3, 0.3]): ctrl = a, frame_skip = 2
 * mj_step calls, then the Gymnasium observation, reward and termination; auto-reset (Reacher
 * every 50 steps, InvertedPendulum on termination or at 1000 steps) with Gymnasium's reset draws
 * and mj_forward. Gymnasium's do_simulation also calls mj_rnePostConstraint, which does not change
 * the state; it is left out unless --rne is given (leaving it out makes MuJoCo faster). Rates are
 * env steps per second of process CPU time, like Google Benchmark's items_per_second.
 *
 * Usage: mujoco_env_peer <models dir> [--rne] [--seconds S] [--filter SUBSTRING]
 */
#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <mujoco/mujoco.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

enum Kind { kReacherV5, kReacherV4, kPendulumV5, kPendulumV4 };

typedef struct {
  const char* name;
  const char* xml;
  enum Kind kind;
} EnvDef;

static const EnvDef kEnvs[] = {
    {"reacher", "reacher.xml", kReacherV5},
    {"reacher-v4", "reacher.xml", kReacherV4},
    {"inverted-pendulum", "inverted_pendulum.xml", kPendulumV5},
    {"inverted-pendulum-v4", "inverted_pendulum.xml", kPendulumV4},
};

/* xoshiro256** for the random actions and resets. */
static uint64_t g_s[4] = {1, 2, 3, 4};
static uint64_t rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
static double uniform(double lo, double hi) {
  const uint64_t r = rotl(g_s[1] * 5, 7) * 9, t = g_s[1] << 17;
  g_s[2] ^= g_s[0];
  g_s[3] ^= g_s[1];
  g_s[1] ^= g_s[2];
  g_s[0] ^= g_s[3];
  g_s[2] ^= t;
  g_s[3] = rotl(g_s[3], 45);
  return lo + (hi - lo) * ((double)(r >> 11) * 0x1.0p-53);
}

/* CPU time of this process, as Google Benchmark's items_per_second uses by default: on a shared
 * machine wall-clock rates mostly measure the other tenants. */
static double now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

typedef struct {
  mjData* d;
  int elapsed;
  double obs[11];
  double reward;
  int terminated;
} Slot;

static int g_tip, g_target;

static void reacher_obs(const mjModel* m, Slot* s, int v4) {
  const mjData* d = s->d;
  (void)m;
  s->obs[0] = cos(d->qpos[0]);
  s->obs[1] = cos(d->qpos[1]);
  s->obs[2] = sin(d->qpos[0]);
  s->obs[3] = sin(d->qpos[1]);
  s->obs[4] = d->qpos[2];
  s->obs[5] = d->qpos[3];
  s->obs[6] = d->qvel[0];
  s->obs[7] = d->qvel[1];
  for (int k = 0; k < 3; ++k) {
    const double diff = d->xpos[3 * g_tip + k] - d->xpos[3 * g_target + k];
    if (k < 2 || v4) s->obs[8 + k] = diff;
  }
}

static void reset(const mjModel* m, Slot* s, enum Kind kind) {
  mjData* d = s->d;
  mj_resetData(m, d);
  if (kind == kReacherV5 || kind == kReacherV4) {
    for (int k = 0; k < m->nq; ++k) d->qpos[k] = m->qpos0[k] + uniform(-0.1, 0.1);
    double gx, gy;
    do {
      gx = uniform(-0.2, 0.2);
      gy = uniform(-0.2, 0.2);
    } while (sqrt(gx * gx + gy * gy) >= 0.2);
    d->qpos[2] = gx;
    d->qpos[3] = gy;
    for (int k = 0; k < m->nv; ++k) d->qvel[k] = uniform(-0.005, 0.005);
    d->qvel[2] = d->qvel[3] = 0.0;
  } else {
    for (int k = 0; k < m->nq; ++k) d->qpos[k] = m->qpos0[k] + uniform(-0.01, 0.01);
    for (int k = 0; k < m->nv; ++k) d->qvel[k] = uniform(-0.01, 0.01);
  }
  mj_forward(m, d);
  if (kind == kReacherV5 || kind == kReacherV4) reacher_obs(m, s, kind == kReacherV4);
  s->elapsed = 0;
}

static void step(const mjModel* m, Slot* s, enum Kind kind, int rne) {
  mjData* d = s->d;
  const int reacher = kind == kReacherV5 || kind == kReacherV4;
  double a[2];
  if (reacher) {
    a[0] = uniform(-1.0, 1.0);
    a[1] = uniform(-1.0, 1.0);
  } else {
    a[0] = uniform(-0.3, 0.3);
  }
  const int nu = reacher ? 2 : 1;
  double pre_dist = 0.0;
  if (kind == kReacherV4) pre_dist = sqrt(s->obs[8] * s->obs[8] + s->obs[9] * s->obs[9] + s->obs[10] * s->obs[10]);
  for (int k = 0; k < nu; ++k) d->ctrl[k] = a[k];
  for (int k = 0; k < 2; ++k) mj_step(m, d);
  if (rne) mj_rnePostConstraint(m, d);
  ++s->elapsed;
  int done = 0;
  if (reacher) {
    reacher_obs(m, s, kind == kReacherV4);
    const double dist = kind == kReacherV4 ? pre_dist : sqrt(s->obs[8] * s->obs[8] + s->obs[9] * s->obs[9]);
    s->reward = -dist - (a[0] * a[0] + a[1] * a[1]);
    s->terminated = 0;
    done = s->elapsed >= 50;
  } else {
    int finite = 1;
    for (int k = 0; k < 2; ++k) {
      s->obs[k] = d->qpos[k];
      s->obs[2 + k] = d->qvel[k];
    }
    for (int k = 0; k < 4; ++k) finite = finite && isfinite(s->obs[k]);
    s->terminated = !finite || fabs(s->obs[1]) > 0.2;
    s->reward = (kind == kPendulumV4 || !s->terminated) ? 1.0 : 0.0;
    done = s->terminated || s->elapsed >= 1000;
  }
  if (done) reset(m, s, kind);
}

int main(int argc, char** argv) {
  if (argc < 2) {
    fprintf(stderr, "usage: %s <models dir> [--rne] [--seconds S] [--filter SUBSTRING]\n", argv[0]);
    return 2;
  }
  int rne = 0;
  double seconds = 2.0;
  const char* filter = "";
  for (int i = 2; i < argc; ++i) {
    if (!strcmp(argv[i], "--rne")) rne = 1;
    else if (!strcmp(argv[i], "--seconds") && i + 1 < argc) seconds = atof(argv[++i]);
    else if (!strcmp(argv[i], "--filter") && i + 1 < argc) filter = argv[++i];
  }
  printf("# MuJoCo %s, mj_rnePostConstraint %s\n", mj_versionString(), rne ? "on" : "off");
  for (size_t e = 0; e < sizeof(kEnvs) / sizeof(kEnvs[0]); ++e) {
    char path[4096], err[1000] = "";
    snprintf(path, sizeof(path), "%s/%s", argv[1], kEnvs[e].xml);
    mjModel* m = mj_loadXML(path, NULL, err, sizeof(err));
    if (!m) {
      fprintf(stderr, "cannot load %s: %s\n", path, err);
      return 1;
    }
    g_tip = mj_name2id(m, mjOBJ_BODY, "fingertip");
    g_target = mj_name2id(m, mjOBJ_BODY, "target");
    const int sizes[2] = {1, 64};
    for (int si = 0; si < 2; ++si) {
      const int n = sizes[si];
      char name[256];
      snprintf(name, sizeof(name), "env_step/%s/%d", kEnvs[e].name, n);
      if (!strstr(name, filter)) continue;
      Slot* slots = calloc((size_t)n, sizeof(Slot));
      for (int i = 0; i < n; ++i) {
        slots[i].d = mj_makeData(m);
        reset(m, &slots[i], kEnvs[e].kind);
      }
      for (int it = 0; it < 200; ++it)  /* warm-up */
        for (int i = 0; i < n; ++i) step(m, &slots[i], kEnvs[e].kind, rne);
      long iterations = 0;
      const double t0 = now();
      double t1 = t0;
      while (t1 - t0 < seconds) {
        for (int rep = 0; rep < 64; ++rep, ++iterations)
          for (int i = 0; i < n; ++i) step(m, &slots[i], kEnvs[e].kind, rne);
        t1 = now();
      }
      printf("%s %.1f\n", name, (double)iterations * n / (t1 - t0));
      fflush(stdout);
      for (int i = 0; i < n; ++i) mj_deleteData(slots[i].d);
      free(slots);
    }
    mj_deleteModel(m);
  }
  return 0;
}
