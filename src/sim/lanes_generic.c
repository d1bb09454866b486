/* The lane kernel for any x86-64 or other CPU (no vector extension asked for), 4 lanes. */
#define LANES       4
#define KERNEL_NAME spurdyn_lanes_generic
#include "lanes_impl.h"
