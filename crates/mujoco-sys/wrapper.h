/* Wrapper header for bindgen: the whole public MuJoCo 2.2.2 C API. */
#include <mujoco/mujoco.h>
