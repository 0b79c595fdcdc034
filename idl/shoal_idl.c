/* SPDX-License-Identifier: Apache-2.0 */
/* Compiles against every generated header, so a renamed type or descriptor
 * fails here, in the library that owns the IDL, rather than in a user. */
#include "shoal_idl.h"

const dds_topic_descriptor_t* const shoal_idl_descriptors[] = {
    &shoal_Measurement_desc,    &shoal_ThrustCommand_desc,  &shoal_AcousticOut_desc,
    &shoal_GroundTruth_desc,    &shoal_DroneTelemetry_desc, &shoal_DroneStatus_desc,
    &shoal_PlantStatus_desc,    &shoal_RunControl_desc,     &shoal_ArmCommand_desc,
    &shoal_RecorderStatus_desc,
};
const size_t shoal_idl_descriptor_count =
    sizeof shoal_idl_descriptors / sizeof shoal_idl_descriptors[0];
