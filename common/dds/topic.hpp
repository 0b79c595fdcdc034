// SPDX-License-Identifier: Apache-2.0
#pragma once
// Typed topic.

#include <dds/dds.h>

#include <string>
#include <string_view>

#include "dds/entity.hpp"
#include "dds/participant.hpp"
#include "dds/qos.hpp"

namespace shoal::dds {

/// A topic of the IDL-generated C type T (e.g. shoal_Measurement).
///
/// Readers and writers created without a QoS inherit the topic's QoS.
/// Throws Error when the topic cannot be created or when the descriptor's
/// sample size is not sizeof(T) (a descriptor of another type).
template <typename T>
class Topic : public Entity {
 public:
  Topic(const Participant& participant, std::string_view name,
        const dds_topic_descriptor_t* descriptor, const Qos& qos)
      : descriptor_(descriptor), name_(name) {
    Create(participant, qos.get());
  }
  /// Default (Cyclone) topic QoS.
  Topic(const Participant& participant, std::string_view name,
        const dds_topic_descriptor_t* descriptor)
      : descriptor_(descriptor), name_(name) {
    Create(participant, nullptr);
  }

  /// The shoal topic of T: name, descriptor and profile from TopicTraits<T>
  /// (the table in qos.hpp), profile settings from `options`.
  explicit Topic(const Participant& participant,
                 const QosOptions& options = {}) requires KnownTopic<T>
      : Topic(participant, TopicTraits<T>::kName, TopicTraits<T>::kDescriptor,
              MakeQos(TopicTraits<T>::kProfile, options)) {}
  /// The shoal topic of T with an explicit QoS.
  Topic(const Participant& participant, const Qos& qos) requires KnownTopic<T>
      : Topic(participant, TopicTraits<T>::kName, TopicTraits<T>::kDescriptor, qos) {}

  const dds_topic_descriptor_t* descriptor() const noexcept { return descriptor_; }
  const std::string& name() const noexcept { return name_; }

 private:
  void Create(const Participant& participant, const dds_qos_t* qos) {
    const std::string call = "dds_create_topic(" + name_ + ")";
    if (descriptor_ == nullptr) throw Error(DDS_RETCODE_BAD_PARAMETER, call, "null descriptor");
    if (descriptor_->m_size != sizeof(T)) {
      throw Error(DDS_RETCODE_BAD_PARAMETER, call,
                  std::string("descriptor ") + descriptor_->m_typename + " has sample size " +
                      std::to_string(descriptor_->m_size) + ", sizeof(T) is " +
                      std::to_string(sizeof(T)));
    }
    Entity::operator=(Entity(
        dds_create_topic(participant.handle(), descriptor_, name_.c_str(), qos, nullptr), call));
  }

  const dds_topic_descriptor_t* descriptor_;
  std::string name_;
};

}  // namespace shoal::dds
