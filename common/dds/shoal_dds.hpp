// SPDX-License-Identifier: Apache-2.0
#pragma once
// Everything of the shoal DDS wrappers (not the adapters, which need Eigen
// and the domain types: include "dds/adapters.hpp" for those).

#include "dds/config.hpp"
#include "dds/entity.hpp"
#include "dds/error.hpp"
#include "dds/participant.hpp"
#include "dds/partitions.hpp"
#include "dds/qos.hpp"
#include "dds/reader.hpp"
#include "dds/sample.hpp"
#include "dds/security.hpp"
#include "dds/senders.hpp"
#include "dds/signal_watcher.hpp"
#include "dds/topic.hpp"
#include "dds/waitset.hpp"
#include "dds/writer.hpp"
