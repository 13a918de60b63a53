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
#include <mujoco/mujoco.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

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
     {"############", "#....#.....#", "#.##.#.#.#.#", "#......#...#", "#.####.###.#", "#..#.#.....#",
      "##.#.#.#.###", "#..#...#...#", "############"},
     800,
     0},
    {"pointmaze-course",
     "pointmaze_medium.xml",
     {"########", "#..##..#", "#..#...#", "##...###", "#..#...#", "#.#..#.#", "#...#..#", "########"},
     300,
     1},
};

/* xoshiro256** for the random actions and resets. */
static uint64_t g_s[4] = {1, 2, 3, 4};
static uint64_t rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
static uint64_t next_u64(void) {
  const uint64_t r = rotl(g_s[1] * 5, 7) * 9, t = g_s[1] << 17;
  g_s[2] ^= g_s[0];
  g_s[3] ^= g_s[1];
  g_s[1] ^= g_s[2];
  g_s[0] ^= g_s[3];
  g_s[2] ^= t;
  g_s[3] = rotl(g_s[3], 45);
  return r;
}
static double uniform(double lo, double hi) { return lo + (hi - lo) * ((double)(next_u64() >> 11) * 0x1.0p-53); }

static double now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

typedef struct {
  int n;
  double xy[128][2];  /* free cell centres, row-major */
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
  d->qvel[0] = clip(d->qvel[0], -5.0, 5.0);  /* PointEnv._clip_velocity, then set_state */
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

int main(int argc, char** argv) {
  if (argc < 2) {
    fprintf(stderr, "usage: %s <models dir> [--seconds S] [--filter SUBSTRING]\n", argv[0]);
    return 2;
  }
  double seconds = 2.0;
  const char* filter = "";
  for (int i = 2; i < argc; ++i) {
    if (!strcmp(argv[i], "--seconds") && i + 1 < argc) seconds = atof(argv[++i]);
    else if (!strcmp(argv[i], "--filter") && i + 1 < argc) filter = argv[++i];
  }
  printf("# MuJoCo %s, PointEnv.step = mj_forward (set_state) + mj_step\n", mj_versionString());
  for (size_t e = 0; e < sizeof(kEnvs) / sizeof(kEnvs[0]); ++e) {
    char path[4096], err[1000] = "";
    snprintf(path, sizeof(path), "%s/%s", argv[1], kEnvs[e].xml);
    mjModel* m = mj_loadXML(path, NULL, err, sizeof(err));
    if (!m) {
      fprintf(stderr, "cannot load %s: %s\n", path, err);
      return 1;
    }
    Cells cells;
    free_cells(&kEnvs[e], &cells);
    const int sizes[2] = {1, 64};
    for (int si = 0; si < 2; ++si) {
      const int n = sizes[si];
      char name[256];
      snprintf(name, sizeof(name), "env_step/%s/%d", kEnvs[e].name, n);
      if (!strstr(name, filter)) continue;
      Slot* slots = calloc((size_t)n, sizeof(Slot));
      for (int i = 0; i < n; ++i) {
        slots[i].d = mj_makeData(m);
        reset(m, &slots[i], &kEnvs[e], &cells);
      }
      for (int it = 0; it < 200; ++it) /* warm-up */
        for (int i = 0; i < n; ++i) step(m, &slots[i], &kEnvs[e], &cells);
      long iterations = 0;
      const double t0 = now();
      double t1 = t0;
      while (t1 - t0 < seconds) {
        for (int rep = 0; rep < 64; ++rep, ++iterations)
          for (int i = 0; i < n; ++i) step(m, &slots[i], &kEnvs[e], &cells);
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
