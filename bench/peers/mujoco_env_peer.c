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

#include "mujoco_peer.h"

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

/* One benchmark's envs: n slots of one kind on one model. */
typedef struct {
  const mjModel* m;
  Slot* slots;
  int n, rne;
  enum Kind kind;
} Run;

static void step_all(void* ctx) {
  Run* r = ctx;
  for (int i = 0; i < r->n; ++i) step(r->m, &r->slots[i], r->kind, r->rne);
}

int main(int argc, char** argv) {
  if (argc < 2) {
    fprintf(stderr, "usage: %s <models dir> [--rne] [--seconds S] [--filter SUBSTRING]\n", argv[0]);
    return 2;
  }
  int rne = 0;
  double seconds;
  const char* filter;
  peer_options(argc, argv, &seconds, &filter, "--rne", &rne);
  printf("# MuJoCo %s, mj_rnePostConstraint %s\n", mj_versionString(), rne ? "on" : "off");
  for (size_t e = 0; e < sizeof(kEnvs) / sizeof(kEnvs[0]); ++e) {
    mjModel* m = peer_load(argv[1], kEnvs[e].xml);
    if (!m) return 1;
    g_tip = mj_name2id(m, mjOBJ_BODY, "fingertip");
    g_target = mj_name2id(m, mjOBJ_BODY, "target");
    for (int si = 0; si < 2; ++si) {
      const int n = kPeerSizes[si];
      char name[256];
      if (!peer_selected(name, kEnvs[e].name, n, filter)) continue;
      Run run = {m, calloc((size_t)n, sizeof(Slot)), n, rne, kEnvs[e].kind};
      for (int i = 0; i < n; ++i) {
        run.slots[i].d = mj_makeData(m);
        reset(m, &run.slots[i], kEnvs[e].kind);
      }
      peer_time(name, n, seconds, step_all, &run);
      for (int i = 0; i < n; ++i) mj_deleteData(run.slots[i].d);
      free(run.slots);
    }
    mj_deleteModel(m);
  }
  return 0;
}
