// SPDX-License-Identifier: Apache-2.0
#include "dds/participant.hpp"

#include <map>
#include <mutex>
#include <utility>

namespace shoal::dds {
namespace detail {

/// A domain created explicitly with dds_create_domain; deleting it deletes
/// every participant in it, so it lives as long as its last Participant.
struct Domain {
  Entity entity;
  std::string config;
};

}  // namespace detail

namespace {

std::mutex& RegistryMutex() {
  static std::mutex m;
  return m;
}

std::map<dds_domainid_t, std::weak_ptr<detail::Domain>>& Registry() {
  static std::map<dds_domainid_t, std::weak_ptr<detail::Domain>> r;
  return r;
}

std::shared_ptr<detail::Domain> AcquireDomain(dds_domainid_t domain_id, const char* config_xml) {
  std::lock_guard lock(RegistryMutex());
  auto& registry = Registry();
  if (auto it = registry.find(domain_id); it != registry.end()) {
    if (auto existing = it->second.lock()) {
      if (config_xml == nullptr || existing->config == config_xml) return existing;
      throw Error(DDS_RETCODE_PRECONDITION_NOT_MET,
                  "dds_create_domain(domain " + std::to_string(domain_id) + ")",
                  "the domain already exists in this process with a different configuration");
    }
    registry.erase(it);
  }
  if (config_xml == nullptr) return nullptr;  // implicit domain, owned by Cyclone
  const std::string call = "dds_create_domain(domain " + std::to_string(domain_id) + ")";
  const dds_entity_t handle = dds_create_domain(domain_id, config_xml);
  if (handle == DDS_RETCODE_PRECONDITION_NOT_MET) {
    throw Error(handle, call,
                "the domain already exists in this process (created implicitly by a participant "
                "without configuration)");
  }
  if (handle < 0) {
    throw Error(handle, call,
                "invalid domain id or configuration (Cyclone logs the reason on stderr)");
  }
  auto domain = std::make_shared<detail::Domain>(detail::Domain{Entity(handle), config_xml});
  registry[domain_id] = domain;
  return domain;
}

Qos PartitionQos(const std::vector<std::string>& partitions) {
  Qos q;
  if (!partitions.empty()) q.Partitions(partitions);
  return q;
}

}  // namespace

Participant::Participant(dds_domainid_t domain_id, const char* config_xml,
                         std::string_view identity, const SecurityFiles* security)
    : domain_id_(domain_id), domain_(AcquireDomain(domain_id, config_xml)) {
  Qos qos;
  if (!identity.empty()) dds_qset_userdata(qos.get(), identity.data(), identity.size());
  if (security != nullptr) ApplySecurity(*security, qos);
  const dds_entity_t handle = dds_create_participant(domain_id, qos.get(), nullptr);
  if (handle < 0 && security != nullptr) {
    throw Error(handle, "dds_create_participant(domain " + std::to_string(domain_id) + ")",
                "DDS Security refused the participant: a plugin did not load, or the "
                "identity, governance or permissions were rejected (Cyclone logs why on stderr)");
  }
  if (handle < 0) {
    throw Error(handle, "dds_create_participant(domain " + std::to_string(domain_id) + ")",
                "invalid domain id (0..232) or configuration; Cyclone logs the reason on stderr");
  }
  Entity::operator=(Entity(handle));
}

Participant& Participant::operator=(Participant&& other) noexcept {
  if (this != &other) {
    reset();  // the participant before its domain
    domain_id_ = other.domain_id_;
    domain_ = std::move(other.domain_);
    Entity::operator=(static_cast<Entity&&>(other));
  }
  return *this;
}

// The participant goes before the domain that holds it (members are
// destroyed before the Entity base, so delete it explicitly first).
Participant::~Participant() { reset(); }

Publisher::Publisher(const Participant& participant, const std::vector<std::string>& partitions)
    : Publisher(participant, PartitionQos(partitions)) {}

Publisher::Publisher(const Participant& participant, const Qos& qos)
    : Entity(dds_create_publisher(participant.handle(), qos.get(), nullptr),
             "dds_create_publisher") {}

Subscriber::Subscriber(const Participant& participant, const std::vector<std::string>& partitions)
    : Subscriber(participant, PartitionQos(partitions)) {}

Subscriber::Subscriber(const Participant& participant, const Qos& qos)
    : Entity(dds_create_subscriber(participant.handle(), qos.get(), nullptr),
             "dds_create_subscriber") {}

}  // namespace shoal::dds
