module;
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>
export module mimic.envs.api;
import mimic.core;

export namespace mimic::envs {

/// Static description of an environment (Gymnasium's spaces and TimeLimit, plus MuJoCo sizes).
struct EnvSpec {
  std::string name;                       // registry name, e.g. "reacher-v4"
  int obs_dim = 0;                        // flat observation size
  int act_dim = 0;                        // action size
  int nq = 0;                             // qpos size in the original MuJoCo model's layout
  int nv = 0;                             // qvel size in the original MuJoCo model's layout
  int aux_dim = 0;                        // env-specific extra state per env (goal, cached kinematics)
  std::vector<double> act_low;            // (act_dim) lower bound of the action space
  std::vector<double> act_high;           // (act_dim) upper bound of the action space
  int max_steps = 0;                      // episode cap (TimeLimit); truncated is set when reached
  double dt = 0.0;                        // seconds per env step
  int render_fps = 0;                     // frames per second of a rendered episode
  std::vector<std::string> reward_terms;  // names of the per-step reward terms in EnvData::reward_terms
};

/// Work objects an env needs while it steps (a physics engine's bodies and their cached
/// kinematics). They belong to the EnvData they serve, not to the Env, so an Env holds no mutable
/// state and separate EnvData (one slice of a batch per thread) step at the same time without
/// locks. Not part of the state: an env writes them from qpos/qvel/aux before it reads them.
class Workspace {
 public:
  virtual ~Workspace() = default;
};

/// EnvData's holder of its Workspace. A copy starts empty, and copy-assignment keeps the target's
/// own, so two EnvData never share one; the env builds a missing one on its next call.
struct WorkspaceSlot {
  WorkspaceSlot() = default;
  /// An empty holder: copies never share a workspace.
  WorkspaceSlot(const WorkspaceSlot&) noexcept {}
  /// Keeps this holder's own workspace.
  WorkspaceSlot& operator=(const WorkspaceSlot&) noexcept { return *this; }
  WorkspaceSlot(WorkspaceSlot&&) noexcept = default;
  WorkspaceSlot& operator=(WorkspaceSlot&&) noexcept = default;
  ~WorkspaceSlot() = default;

  const void* owner = nullptr;      // the Env whose make_workspace built `work`
  std::unique_ptr<Workspace> work;  // null until the env needs one
};

/// Mutable state of N environments, one flat block (MuJoCo's mjData habit). Every field is
/// sized by Env::make_data and never reallocated by reset or step. Copying it copies the state
/// (a snapshot that steps identically); the copy builds its own workspace.
struct EnvData {
  int n_envs = 0;
  bool auto_reset = false;               // reset an env inside step() when it terminates or truncates
  std::vector<double> qpos;              // (n_envs x nq)
  std::vector<double> qvel;              // (n_envs x nv)
  std::vector<double> aux;               // (n_envs x aux_dim) env-specific state (e.g. goal)
  std::vector<double> obs;               // (n_envs x obs_dim) observation after the last reset or step
  std::vector<double> final_obs;         // (n_envs x obs_dim) with auto_reset: the observation that ended the episode
  std::vector<double> reward;            // (n_envs) reward of the last step
  std::vector<double> reward_terms;      // (n_envs x spec.reward_terms.size()) info reward terms of the last step
  std::vector<std::uint8_t> terminated;  // (n_envs) the last step ended the episode (MDP termination)
  std::vector<std::uint8_t> truncated;   // (n_envs) the last step reached max_steps
  std::vector<std::uint8_t> success;     // (n_envs) the course success criterion at the current state
  std::vector<std::uint8_t> invalid;     // (n_envs) the last action was non-finite: state kept, episode terminated
  std::vector<double> distance;          // (n_envs) distance to the goal at the current state (env-specific)
  std::vector<int> elapsed;              // (n_envs) steps since the last reset
  std::vector<core::RngState> rng;       // (n_envs) each env's reset stream
  WorkspaceSlot workspace;               // the env's work objects for these envs (not state)
};

/// Envs [begin, begin + count) of `data` as an EnvData of their own: a copy of their state (one
/// thread's share of a batch; it steps exactly as those envs step inside `data`).
[[nodiscard]] EnvData slice(const EnvData& data, int begin, int count);

/// Writes the state of `part` (from slice) back as envs [begin, begin + part.n_envs) of `data`.
void assign_slice(EnvData& data, int begin, const EnvData& part);

/// An immutable environment model; all mutable state lives in EnvData (its work objects in
/// EnvData::workspace), so one Env steps different EnvData on different threads without locks.
/// Calls are batched: one virtual call per batch, never per element.
class Env {
 public:
  virtual ~Env() = default;
  /// The environment's spaces and sizes.
  [[nodiscard]] virtual const EnvSpec& spec() const = 0;
  /// Allocates state for `n_envs` environments (the only allocation; reset and step do none).
  [[nodiscard]] EnvData make_data(int n_envs) const;
  /// Seeds env i's stream with Rng(seed).split(i) and resets every env.
  void reset(EnvData& data, std::uint64_t seed) const;
  /// Resets env `i` from its own stream: clears its flags and step count, then reset_model.
  void reset_env(EnvData& data, int i) const;
  /// Advances every env by one step. `actions` is (n_envs x act_dim), raw (the env clamps as the
  /// original does; rewards use the raw action). A non-finite action leaves that env's state
  /// unchanged and sets invalid = terminated = 1 with reward 0.
  virtual void step(EnvData& data, std::span<const double> actions) const = 0;
  /// Writes env `i`'s physical state (MuJoCo layout; aux may be empty to keep it) and recomputes
  /// its observation, as Gymnasium's set_state does. Sizes are checked.
  virtual void set_state(EnvData& data, int i, std::span<const double> qpos, std::span<const double> qvel,
                         std::span<const double> aux = {}) const = 0;

  /// Observation of env i (a view into data.obs).
  [[nodiscard]] std::span<const double> obs(const EnvData& data, int i) const;

 protected:
  /// Draws env `i`'s initial state from `rng` (Gymnasium's reset_model draws, in the original
  /// order), writes qpos/qvel/aux and the observation, success and distance.
  virtual void reset_model(EnvData& data, int i, core::Rng& rng) const = 0;
  /// A new workspace for one EnvData (make_data builds it); nullptr = the env needs none.
  [[nodiscard]] virtual std::unique_ptr<Workspace> make_workspace() const { return nullptr; }
  /// `data`'s workspace, built first when `data` holds none of this env's (a copy, a slice, an
  /// EnvData of another env). Null only when make_workspace returns null.
  Workspace* workspace(EnvData& data) const;
};

/// A scripted oracle that labels any state (DAgger, demonstrations). Experts may keep per-env
/// state (waypoint controllers), so begin_episode is called at each episode start.
class Expert {
 public:
  virtual ~Expert() = default;
  /// Prepares per-env state for `n_envs` envs; `seed` drives any randomness of the expert.
  virtual void prepare(int n_envs, std::uint64_t seed) = 0;
  /// Called when env `i` starts an episode with observation `obs`.
  virtual void begin_episode(int i, std::span<const double> obs) = 0;
  /// Writes the expert's action for env `i` at observation `obs` into `action` (act_dim).
  virtual void act(int i, std::span<const double> obs, std::span<double> action) = 0;
};

/// Uniform random actions within [low, high] for every env (benchmarks, smoke tests).
void random_actions(const EnvSpec& spec, core::Rng& rng, std::span<double> actions, double scale = 1.0);

/// Marks invalid the envs whose action row has a NaN or Inf; returns true when all are finite.
bool flag_nonfinite_actions(const EnvSpec& spec, EnvData& data, std::span<const double> actions);

/// Common bookkeeping after a step: advances elapsed, sets truncated at max_steps, and with
/// auto_reset copies obs to final_obs and resets finished envs. Envs call it at the end of step().
/// After an auto-reset, reward, reward_terms, terminated, truncated, invalid, success and distance
/// still describe the step that ended the episode; qpos/qvel/obs are the new episode's.
void finish_step(const Env& env, EnvData& data);

}  // namespace mimic::envs
