/* The lane kernel for avx512, 8 lanes. */
#define LANES       8
#define KERNEL_NAME spurdyn_lanes_avx512
#include "lanes_impl.h"
