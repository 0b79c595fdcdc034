// SPDX-License-Identifier: Apache-2.0
/* Umbrella header of the generated shoal topic types (C and C++). */
#ifndef SHOAL_IDL_H
#define SHOAL_IDL_H

#include <stddef.h>

#include "acoustic_out.h"
#include "arm_command.h"
#include "drone_status.h"
#include "drone_telemetry.h"
#include "ground_truth.h"
#include "measurement.h"
#include "plant_status.h"
#include "recorder_status.h"
#include "run_control.h"
#include "thrust_command.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Every shoal topic descriptor, in the order of the .idl list in
 * idl/CMakeLists.txt. */
extern const dds_topic_descriptor_t* const shoal_idl_descriptors[];
extern const size_t shoal_idl_descriptor_count;

#ifdef __cplusplus
}
#endif

#endif /* SHOAL_IDL_H */
