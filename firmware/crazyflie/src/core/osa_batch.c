/* The controller core's osa_batch.c as one object of the firmware build (Kbuild builds
 * only sources inside the app; check.sh keeps this folder equal to core/src). */
#include "../../../../core/src/osa_batch.c"
