/* The Python <-> C contract: every header the Python package calls into.
 *
 * binding/generate_cffi.py runs the C preprocessor over this file and gives
 * cffi the declarations of these headers (and their integer #defines) as
 * its cdef, so the binding (osampc._osampc_cffi) is generated from the
 * headers at build time and nothing of them is written again in Python. */
#ifndef OSAMPC_API_H
#define OSAMPC_API_H

#include "osampc/osa.h"
#include "osampc/box_qp4.h"
#include "osampc/sim.h"
#include "osampc/estimation.h"
#include "osampc/sensing.h"
#include "osampc/qp_batch.h"
#include "osampc/pid.h"
#include "osampc/se3.h"
#include "osampc/lqr.h"
#include "osampc/run_metrics.h"
#include "osampc/estimator.h"
#include "osampc/attitude_filter.h"
#include "osampc/position_filter.h"

#endif
