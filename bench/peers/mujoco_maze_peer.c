/* MuJoCo peer of mimic's env_step/pointmaze-* benchmarks: steps the Gymnasium-Robotics maze scenes
 * (tests/testdata/golden/models/pointmaze_*.xml) with Debian's libmujoco-dev the way
 * Gymnasium-Robotics PointMaze v3 does, and prints "env_step/<env>/<n_envs> <env steps per second>".
 *
 * One iteration = one step of all n_envs envs (separate mjData each, single thread) on uniform
 * random actions in [-1, 1]. One env step is PointEnv.step: clip a, clip qvel to [-5, 5] and
 * set_state (mj_forward), ctrl = a, one mj_step; then the dict observation, the sparse reward and
 * success (and, for the course env, termination). Auto-reset at the cap (300 / 300 / 600 / 800;
 * course: 300 or on success) with Maze's goal / start draws and mj_forward. Rates are env steps
 * per second of process CPU time, like Google Benchmark's items_per_second.
 *
 * Usage: mujoco_maze_peer <models dir> [--seconds S] [--filter SUBSTRING]
 */
#define _POSIX_C_SOURCE 199309L
#include <math.h>

#include "mujoco_peer.h"

typedef struct {
  const char* name;
  const char* xml;
  const char* rows[9];
  int cap;
  int course;
} EnvDef;

static const EnvDef kEnvs[] = {
    {"pointmaze-umaze", "pointmaze_umaze.xml", {"#####", "#...#", "###.#", "#...#", "#####"}, 300, 0},
    {"pointmaze-open", "pointmaze_open.xml", {"#######", "#.....#", "#.....#", "#.....#", "#######"}, 300, 0},
    {"pointmaze-medium",
     "pointmaze_medium.xml",
     {"########", "#..##..#", "#..#...#", "##...###", "#..#...#", "#.#..#.#", "#...#..#", "########"},
     600,
     0},
    {"pointmaze-large",
     "pointmaze_large.xml",
     {"############", "#....#.....#", "#.##.#.#.#.#", "#......#...#", "#.####.###.#", "#..#.#.....#", "##.#.#.#.###",
      "#..#...#...#", "############"},
     800,
     0},
    {"pointmaze-course",
     "pointmaze_medium.xml",
     {"########", "#..##..#", "#..#...#", "##...###", "#..#...#", "#.#..#.#", "#...#..#", "########"},
     300,
     1},
};

typedef struct {
  int n;
  double xy[128][2]; /* free cell centres, row-major */
} Cells;

typedef struct {
  mjData* d;
  int elapsed;
  double goal[2];
  double obs[8];
  double reward;
  int success, terminated;
} Slot;

static void free_cells(const EnvDef* e, Cells* c) {
  int rows = 0;
  while (rows < 9 && e->rows[rows]) ++rows;
  const int cols = (int)strlen(e->rows[0]);
  c->n = 0;
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < cols; ++j)
      if (e->rows[i][j] != '#') {
        c->xy[c->n][0] = (j + 0.5) - cols / 2.0;
        c->xy[c->n][1] = rows / 2.0 - (i + 0.5);
        ++c->n;
      }
}

static void observe(Slot* s, int course) {
  const mjData* d = s->d;
  s->obs[0] = d->qpos[0];
  s->obs[1] = d->qpos[1];
  s->obs[2] = d->qvel[0];
  s->obs[3] = d->qvel[1];
  if (!course) {
    s->obs[4] = d->qpos[0];
    s->obs[5] = d->qpos[1];
    s->obs[6] = s->goal[0];
    s->obs[7] = s->goal[1];
  }
  const double dx = d->qpos[0] - s->goal[0], dy = d->qpos[1] - s->goal[1];
  s->success = sqrt(dx * dx + dy * dy) <= 0.45;
}

static void reset(const mjModel* m, Slot* s, const EnvDef* e, const Cells* c) {
  mjData* d = s->d;
  mj_resetData(m, d);
  double start[2];
  if (e->course) {
    s->goal[0] = -2.0;
    s->goal[1] = 2.0;
    start[0] = -0.5 + uniform(-0.25, 0.25);
    start[1] = -2.0 + uniform(-0.25, 0.25);
  } else {
    const int g = (int)(next_u64() % (uint64_t)c->n);
    s->goal[0] = c->xy[g][0] + uniform(-0.25, 0.25);
    s->goal[1] = c->xy[g][1] + uniform(-0.25, 0.25);
    int r;
    do {
      r = (int)(next_u64() % (uint64_t)c->n);
    } while (hypot(c->xy[r][0] - s->goal[0], c->xy[r][1] - s->goal[1]) <= 0.5);
    start[0] = c->xy[r][0] + uniform(-0.25, 0.25);
    start[1] = c->xy[r][1] + uniform(-0.25, 0.25);
  }
  d->qpos[0] = start[0];
  d->qpos[1] = start[1];
  d->qvel[0] = d->qvel[1] = 0.0;
  mj_forward(m, d);
  observe(s, e->course);
  s->elapsed = 0;
}

static double clip(double v, double lo, double hi) { return v < lo ? lo : (v > hi ? hi : v); }

static void step(const mjModel* m, Slot* s, const EnvDef* e, const Cells* c) {
  mjData* d = s->d;
  const double a0 = clip(uniform(-1.0, 1.0), -1.0, 1.0), a1 = clip(uniform(-1.0, 1.0), -1.0, 1.0);
  d->qvel[0] = clip(d->qvel[0], -5.0, 5.0); /* PointEnv._clip_velocity, then set_state */
  d->qvel[1] = clip(d->qvel[1], -5.0, 5.0);
  mj_forward(m, d);
  d->ctrl[0] = a0;
  d->ctrl[1] = a1;
  mj_step(m, d);
  ++s->elapsed;
  observe(s, e->course);
  s->reward = s->success ? 1.0 : 0.0;
  s->terminated = e->course && s->success;
  if (s->terminated || s->elapsed >= e->cap) reset(m, s, e, c);
}

/* One benchmark's envs: n slots of one maze. */
typedef struct {
  const mjModel* m;
  Slot* slots;
  int n;
  const EnvDef* e;
  const Cells* cells;
} Run;

static void step_all(void* ctx) {
  Run* r = ctx;
  for (int i = 0; i < r->n; ++i) step(r->m, &r->slots[i], r->e, r->cells);
}

int main(int argc, char** argv) {
  if (argc < 2) {
    fprintf(stderr, "usage: %s <models dir> [--seconds S] [--filter SUBSTRING]\n", argv[0]);
    return 2;
  }
  double seconds;
  const char* filter;
  peer_options(argc, argv, &seconds, &filter, NULL, NULL);
  printf("# MuJoCo %s, PointEnv.step = mj_forward (set_state) + mj_step\n", mj_versionString());
  for (size_t e = 0; e < sizeof(kEnvs) / sizeof(kEnvs[0]); ++e) {
    mjModel* m = peer_load(argv[1], kEnvs[e].xml);
    if (!m) return 1;
    Cells cells;
    free_cells(&kEnvs[e], &cells);
    for (int si = 0; si < 2; ++si) {
      const int n = kPeerSizes[si];
      char name[256];
      if (!peer_selected(name, kEnvs[e].name, n, filter)) continue;
      Run run = {m, calloc((size_t)n, sizeof(Slot)), n, &kEnvs[e], &cells};
      for (int i = 0; i < n; ++i) {
        run.slots[i].d = mj_makeData(m);
        reset(m, &run.slots[i], &kEnvs[e], &cells);
      }
      peer_time(name, n, seconds, step_all, &run);
      for (int i = 0; i < n; ++i) mj_deleteData(run.slots[i].d);
      free(run.slots);
    }
    mj_deleteModel(m);
  }
  return 0;
}
