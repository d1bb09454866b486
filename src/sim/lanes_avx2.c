/* The lane kernel for avx2, 4 lanes. */
#define LANES       4
#define KERNEL_NAME spurdyn_lanes_avx2
#include "lanes_impl.h"
