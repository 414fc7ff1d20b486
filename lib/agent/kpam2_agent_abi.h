/* The kpam2 agent plug-in ABI, version 1: what a shared library implements so that kpam2 can run
 * it as a method (a scenario's {"name": …, "trials": …, "agent": {"plugin": "lib.so", "params": {…}}}).
 * Plain C: no C++ type crosses the boundary. Loaded with dlopen; kpam2_agent_abi_version() must
 * return KPAM2_AGENT_ABI_VERSION, and the four functions are resolved once per library.
 *
 * What the agent sees and returns is what the paper's agents see and return (Fig. 5): time, the
 * perceived keypoints in the nominal frame N (the perceived fixture keypoint's frame), the wrench
 * at the held keypoint in its own frame K; it returns a keypoint twist, wrench or impedance command
 * in N, and may say it is done. One agent object per trial; steps at the scenario's control
 * period. The protocol is documented in examples/agents/README.md.
 *
 * Frames: a pose X is a 4×4 homogeneous matrix, column-major (X[12..14] the translation, m).
 * Wrenches and twists are [angular; linear]: [τ (N·m); f (N)], [ω (rad/s); v (m/s)]. */
#ifndef KPAM2_AGENT_ABI_H
#define KPAM2_AGENT_ABI_H

#ifdef __cplusplus
extern "C" {
#endif

#define KPAM2_AGENT_ABI_VERSION 1
#define KPAM2_MAX_KEYPOINTS 8
#define KPAM2_NAME_LEN 32
#define KPAM2_ERROR_LEN 256
#define KPAM2_MAX_JOINTS 16

typedef struct {
  char name[KPAM2_NAME_LEN]; /* e.g. "peg_end", "hole_top" (NUL-terminated) */
  double X_NK[16];           /* the keypoint's pose in N */
} kpam2_keypoint;

typedef struct {
  double time_s;             /* since the closed loop started */
  double dt_s;               /* the control period */
  int num_keypoints;         /* the held keypoint first, then the fixture's */
  kpam2_keypoint keypoints[KPAM2_MAX_KEYPOINTS];
  double F_K_K[6];           /* the wrist reading re-expressed at the held keypoint, in K */
  double F_S_S[6];           /* the raw wrist reading at the sensor frame S, in S (optional input) */
  int num_joints;            /* the arm's joints (and fingers), at most KPAM2_MAX_JOINTS */
  double q[KPAM2_MAX_JOINTS]; /* joint positions (rad, m) (optional input) */
  double v[KPAM2_MAX_JOINTS]; /* joint velocities (optional input) */
} kpam2_agent_input;

enum { KPAM2_COMMAND_TWIST = 0, KPAM2_COMMAND_WRENCH = 1, KPAM2_COMMAND_IMPEDANCE = 2 };

typedef struct {
  int type;                  /* KPAM2_COMMAND_* */
  double V_NK[6];            /* twist: the held keypoint's velocity in N; impedance: reference velocity */
  double F_K[6];             /* wrench the keypoint applies, in N's axes; impedance: feed-forward */
  double X_NK_ref[16];       /* impedance: reference pose of the held keypoint in N */
  double stiffness[6];       /* impedance gains along N's axes, [rot (N·m/rad); trans (N/m)]; < 0: default */
  double damping[6];         /* [N·m·s/rad; N·s/m]; < 0: the controller's default */
  int done;                  /* nonzero: the agent considers the task finished (the trial settles, is scored) */
  int give_up;               /* nonzero: the agent stops; the trial ends now, scored from where things are */
  char phase[KPAM2_NAME_LEN]; /* for logs (NUL-terminated) */
} kpam2_agent_output;

typedef struct {
  const char* task;          /* the task's id (kpam2 tasks lists them) */
  const char* method;        /* the method's name in the scenario */
  const char* instance;      /* the instance's name */
  const char* params_json;   /* the scenario's agent "params", as JSON text ("{}" when absent) */
  int trial;                 /* the trial's index (the same draws for every method) */
  unsigned long long seed;   /* the trial's derived seed (for an agent's own randomness) */
} kpam2_trial_info;

/* The functions a plug-in exports (extern "C", these names). create returns NULL and writes a
 * message into error (KPAM2_ERROR_LEN bytes) when it cannot start; step returns 0, or nonzero
 * with a message: the trial then fails with `agent_error`, as it does for a non-finite output. */
int kpam2_agent_abi_version(void);
void* kpam2_agent_create(const kpam2_trial_info* info, char* error);
int kpam2_agent_step(void* agent, const kpam2_agent_input* input, kpam2_agent_output* output, char* error);
void kpam2_agent_destroy(void* agent);

#ifdef __cplusplus
}
#endif

#endif /* KPAM2_AGENT_ABI_H */
