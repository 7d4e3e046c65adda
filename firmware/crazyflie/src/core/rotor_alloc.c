/* The controller core's rotor_alloc.c as one object of the firmware build (Kbuild builds
 * only sources inside the app; check.sh keeps this folder equal to core/src). */
#include "../../../../core/src/rotor_alloc.c"
