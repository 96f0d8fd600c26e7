// The message types of the IDL topics (idl/*.idl, generated at build time by
// fastddsgen into plain C++ classes: vg::PointCloud, vg::ObjectEstimate,
// vg::GraspCommand, vg::VacuumStatus) and their CDR codec. The codec is
// compiled into the vacgrasp_msgs library, so a component needs no DDS header.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "PointCloud.h"
#include "ObjectEstimate.h"
#include "GraspCommand.h"
#include "VacuumStatus.h"

namespace vacgrasp {

template <class T>
struct MessageTraits;

#define VACGRASP_DECLARE_MESSAGE(Type)                                                        \
  template <>                                                                                 \
  struct MessageTraits<Type> {                                                                \
    static const char* type_name();                                                           \
  };                                                                                          \
  void serialize_message(const Type& message, std::vector<std::uint8_t>& cdr_out);            \
  void deserialize_message(const std::vector<std::uint8_t>& cdr, Type& message_out);

VACGRASP_DECLARE_MESSAGE(vg::PointCloud)
VACGRASP_DECLARE_MESSAGE(vg::ObjectEstimate)
VACGRASP_DECLARE_MESSAGE(vg::GraspCommand)
VACGRASP_DECLARE_MESSAGE(vg::VacuumStatus)
#undef VACGRASP_DECLARE_MESSAGE

// Names of every message type, for tools and error messages.
std::vector<std::string> known_message_types();

}  // namespace vacgrasp
