/* Scaffolding shared by the MuJoCo peers of env_bench (mujoco_env_peer.c, mujoco_maze_peer.c):
 * their random stream, CPU-time clock, command-line options, model loading and the timed loop
 * that prints one "env_step/<env>/<n_envs> <env steps per second>" line. Each peer keeps its own
 * envs (slots, reset, step). Include once, after _POSIX_C_SOURCE is defined. */
#ifndef MIMIC_BENCH_PEERS_MUJOCO_PEER_H
#define MIMIC_BENCH_PEERS_MUJOCO_PEER_H

#include <mujoco/mujoco.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

/* xoshiro256** for the random actions and resets. */
static uint64_t g_s[4] = {1, 2, 3, 4};
static inline uint64_t rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
static inline uint64_t next_u64(void) {
  const uint64_t r = rotl(g_s[1] * 5, 7) * 9, t = g_s[1] << 17;
  g_s[2] ^= g_s[0];
  g_s[3] ^= g_s[1];
  g_s[1] ^= g_s[2];
  g_s[0] ^= g_s[3];
  g_s[2] ^= t;
  g_s[3] = rotl(g_s[3], 45);
  return r;
}
static inline double uniform(double lo, double hi) { return lo + (hi - lo) * ((double)(next_u64() >> 11) * 0x1.0p-53); }

/* CPU time of this process, as Google Benchmark's items_per_second uses by default: on a shared
 * machine wall-clock rates mostly measure the other tenants. */
static inline double now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Options after <models dir>: --seconds S (default 2), --filter SUBSTRING (default all) and, when
 * `flag` is not NULL, that switch (*flag_set = 1 when given). */
static inline void peer_options(int argc, char** argv, double* seconds, const char** filter, const char* flag,
                                int* flag_set) {
  *seconds = 2.0;
  *filter = "";
  for (int i = 2; i < argc; ++i) {
    if (flag && !strcmp(argv[i], flag))
      *flag_set = 1;
    else if (!strcmp(argv[i], "--seconds") && i + 1 < argc)
      *seconds = atof(argv[++i]);
    else if (!strcmp(argv[i], "--filter") && i + 1 < argc)
      *filter = argv[++i];
  }
}

/* Loads <dir>/<xml>; NULL (after a message on stderr) when MuJoCo cannot. */
static inline mjModel* peer_load(const char* dir, const char* xml) {
  char path[4096], err[1000] = "";
  snprintf(path, sizeof(path), "%s/%s", dir, xml);
  mjModel* m = mj_loadXML(path, NULL, err, sizeof(err));
  if (!m) fprintf(stderr, "cannot load %s: %s\n", path, err);
  return m;
}

/* The batch sizes every peer times, as env_bench does. */
static const int kPeerSizes[2] = {1, 64};

/* Writes the benchmark name of env `env` with n envs to name (size 256); 0 when `filter` rejects it. */
static inline int peer_selected(char name[256], const char* env, int n, const char* filter) {
  snprintf(name, 256, "env_step/%s/%d", env, n);
  return strstr(name, filter) != NULL;
}

/* One iteration = step_all(ctx): one step of all n envs. 200 warm-up iterations, then iterations
 * in groups of 64 until `seconds` of CPU time have passed; prints "name <env steps per second>". */
static inline void peer_time(const char* name, int n, double seconds, void (*step_all)(void*), void* ctx) {
  for (int it = 0; it < 200; ++it) step_all(ctx); /* warm-up */
  long iterations = 0;
  const double t0 = now();
  double t1 = t0;
  while (t1 - t0 < seconds) {
    for (int rep = 0; rep < 64; ++rep, ++iterations) step_all(ctx);
    t1 = now();
  }
  printf("%s %.1f\n", name, (double)iterations * n / (t1 - t0));
  fflush(stdout);
}

#endif
