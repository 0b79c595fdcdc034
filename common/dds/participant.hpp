// SPDX-License-Identifier: Apache-2.0
#pragma once
// Domain participant, publisher and subscriber.

#include <dds/dds.h>

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "dds/entity.hpp"
#include "dds/qos.hpp"
#include "dds/security.hpp"

namespace shoal::dds {

namespace detail {
struct Domain;
}

/// A domain participant.
///
/// With `config_xml` (a Cyclone XML configuration string, e.g.
/// kLoopbackConfig), the domain is first created in this process with
/// dds_create_domain(domain_id, config_xml). Participants of one process share
/// one domain instance per id: a second Participant on the same id with the
/// same configuration, or with nullptr, joins it and keeps it alive; a
/// different configuration throws. Without a configuration, Cyclone creates
/// the domain implicitly from CYCLONEDDS_URI (or its defaults).
///
/// `identity` (e.g. "shoal-drone/2") goes into the participant's USER_DATA
/// QoS, so tools and tests can tell from discovery alone which process owns
/// which endpoints (Cyclone 0.10 has no entity names).
///
/// With `security` (files checked by CheckSecurity first), the participant
/// runs DDS Security: it authenticates, is authorised by its permissions and
/// encrypts as the governance says, and sees only participants of the same CAs.
///
/// Throws Error when the domain id is invalid (Cyclone accepts 0..232), the
/// configuration does not parse (Cyclone logs the reason on stderr), or the
/// domain already exists in this process with another configuration.
class Participant : public Entity {
 public:
  explicit Participant(dds_domainid_t domain_id, const char* config_xml = nullptr,
                       std::string_view identity = {}, const SecurityFiles* security = nullptr);
  Participant(Participant&&) noexcept = default;
  Participant& operator=(Participant&& other) noexcept;
  ~Participant();

  dds_domainid_t domain_id() const noexcept { return domain_id_; }

 private:
  dds_domainid_t domain_id_;
  std::shared_ptr<detail::Domain> domain_;  // set when the domain was created explicitly
};

/// Publisher in the given partitions (empty: the default partition "").
class Publisher : public Entity {
 public:
  explicit Publisher(const Participant& participant,
                     const std::vector<std::string>& partitions = {});
  /// Publisher with a full QoS (partition, presentation, ...).
  Publisher(const Participant& participant, const Qos& qos);
};

/// Subscriber in the given partitions (empty: the default partition "").
/// Partition names may use wildcards: "drone/*" matches every drone partition.
class Subscriber : public Entity {
 public:
  explicit Subscriber(const Participant& participant,
                      const std::vector<std::string>& partitions = {});
  Subscriber(const Participant& participant, const Qos& qos);
};

}  // namespace shoal::dds
