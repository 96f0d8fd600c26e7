// The message types of the IDL topics (idl/*.idl, generated at build time by
// fastddsgen into plain C++ classes: vg::PointCloud, vg::ObjectEstimate,
// vg::GraspCommand, vg::VacuumStatus, vg::Clock, vg::ProcessHealth, vg::CellTrigger,
// vg::CellStatus, vg::GripperCommand) and their CDR codec. The codec is
// compiled into the vacgrasp_msgs library, so a component needs no DDS header.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "PointCloud.h"
#include "ObjectEstimate.h"
#include "GraspCommand.h"
#include "VacuumStatus.h"
#include "Clock.h"
#include "ProcessHealth.h"
#include "CellTrigger.h"
#include "CellStatus.h"
#include "GripperCommand.h"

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
VACGRASP_DECLARE_MESSAGE(vg::Clock)
VACGRASP_DECLARE_MESSAGE(vg::ProcessHealth)
VACGRASP_DECLARE_MESSAGE(vg::CellTrigger)
VACGRASP_DECLARE_MESSAGE(vg::CellStatus)
VACGRASP_DECLARE_MESSAGE(vg::GripperCommand)
#undef VACGRASP_DECLARE_MESSAGE

// Names of every message type ("vg::PointCloud", ...), for tools and errors.
std::vector<std::string> known_message_types();
// "PointCloud" or "vg::PointCloud" -> "vg::PointCloud"; "" when unknown.
std::string resolve_message_type(const std::string& name);
// The IDL text of a topic type with every type it uses, no preprocessor lines
// (the omgidl schema that recordings carry). Throws for an unknown type.
const std::string& message_schema_idl(const std::string& type_name);

}  // namespace vacgrasp
