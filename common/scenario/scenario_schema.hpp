// SPDX-License-Identifier: Apache-2.0
#pragma once
// The scenario schema: one table per section of a scenario file
// (scenario_schema.cpp: the top level, vehicles, graph, reference, onboard,
// faults; scenario_schema_control.cpp; scenario_schema_world.cpp), read by
// the loader (scenario.cpp) and printed as docs/scenario-reference.md
// (ScenarioReferenceMarkdown, scenario.hpp).

#include <string_view>

#include "scenario/scenario.hpp"
#include "scenario/schema.hpp"

namespace shoal {

inline constexpr std::string_view kModelBlueRov1 = "bluerov1-3dof";
inline constexpr std::string_view kModelBlueRov2 = "bluerov2-heavy-6dof";
/// Depths a scenario may ask for: the surface down to the BlueROV2's rated 100 m.
inline constexpr double kMaxDepthM = 100.0;

/// The table of the whole file (its top level, holding every other section).
const schema::Section<Scenario>& ScenarioSchema();

// The sections of the control law (scenario_schema_control.cpp).
const schema::Section<ControllerParams>& ControllerSchema();
const schema::Section<CollisionAvoidanceParams>& CollisionAvoidanceSchema();
const schema::Section<ObstacleAvoidanceParams>& ObstacleAvoidanceSchema();
const schema::Section<ObstacleRepulsionParams>& ObstacleRepulsionSchema();
/// formation: FormationParams and the formation's shape, both in Scenario.
const schema::Section<Scenario>& FormationSchema();

// The sections of the world (scenario_schema_world.cpp).
const schema::Section<ObstacleSpec>& ObstaclesSchema();  ///< one element of obstacles
const schema::Section<PassageSpec>& PassagesSchema();    ///< one element of passages
const schema::Section<DisturbanceSpec>& DisturbanceSchema();
const schema::Section<SensorSpec>& SensorsSchema();
const schema::Section<ChannelSpec>& ChannelSchema();

/// The schema described with the defaults of a default-constructed Scenario.
schema::SectionDoc DescribeScenarioSchema();

}  // namespace shoal
