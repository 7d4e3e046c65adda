/* The controller core's position_filter.c as one object of the firmware build (Kbuild builds
 * only sources inside the app; check.sh keeps this folder equal to core/src). */
#include "../../../../core/src/position_filter.c"
