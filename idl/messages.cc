// CDR codec of the topic types. The only translation unit that touches Fast
// CDR on behalf of components, so component code needs no DDS header.
#include <vacgrasp/messages.hpp>

#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <fastcdr/exceptions/Exception.h>

#include <map>
#include <stdexcept>

namespace vacgrasp {
namespace detail {
const std::map<std::string, std::string>& schema_texts();
}

namespace {

template <class T>
void serialize_any(const T& message, std::vector<std::uint8_t>& cdr_out) {
  constexpr std::size_t kEncapsulationBytes = 4;
  const std::size_t needed = T::getCdrSerializedSize(message) + kEncapsulationBytes;
  if (cdr_out.size() < needed) cdr_out.resize(needed);
  eprosima::fastcdr::FastBuffer buffer(reinterpret_cast<char*>(cdr_out.data()), cdr_out.size());
  eprosima::fastcdr::Cdr cdr(buffer, eprosima::fastcdr::Cdr::DEFAULT_ENDIAN,
                             eprosima::fastcdr::Cdr::DDS_CDR);
  cdr.serialize_encapsulation();
  message.serialize(cdr);
  cdr_out.resize(cdr.getSerializedDataLength());
}

template <class T>
void deserialize_any(const std::vector<std::uint8_t>& cdr_in, T& message_out, const char* type_name) {
  if (cdr_in.size() < 4) {
    throw std::runtime_error(std::string("cannot decode ") + type_name + ": " +
                             std::to_string(cdr_in.size()) + " bytes is shorter than the CDR header");
  }
  // Fast CDR reads through a non-const buffer but does not write to it.
  eprosima::fastcdr::FastBuffer buffer(
      reinterpret_cast<char*>(const_cast<std::uint8_t*>(cdr_in.data())), cdr_in.size());
  eprosima::fastcdr::Cdr cdr(buffer, eprosima::fastcdr::Cdr::DEFAULT_ENDIAN,
                             eprosima::fastcdr::Cdr::DDS_CDR);
  try {
    cdr.read_encapsulation();
    message_out.deserialize(cdr);
  } catch (const eprosima::fastcdr::exception::Exception& e) {
    throw std::runtime_error(std::string("cannot decode ") + type_name + " from " +
                             std::to_string(cdr_in.size()) + " bytes: " + e.what());
  }
}

}  // namespace

#define VACGRASP_DEFINE_MESSAGE(Type, name)                                                 \
  const char* MessageTraits<Type>::type_name() { return name; }                             \
  void serialize_message(const Type& message, std::vector<std::uint8_t>& cdr_out) {         \
    serialize_any(message, cdr_out);                                                        \
  }                                                                                         \
  void deserialize_message(const std::vector<std::uint8_t>& cdr, Type& message_out) {       \
    deserialize_any(cdr, message_out, name);                                                \
  }

VACGRASP_DEFINE_MESSAGE(vg::PointCloud, "vg::PointCloud")
VACGRASP_DEFINE_MESSAGE(vg::ObjectEstimate, "vg::ObjectEstimate")
VACGRASP_DEFINE_MESSAGE(vg::GraspCommand, "vg::GraspCommand")
VACGRASP_DEFINE_MESSAGE(vg::VacuumStatus, "vg::VacuumStatus")
VACGRASP_DEFINE_MESSAGE(vg::Clock, "vg::Clock")
VACGRASP_DEFINE_MESSAGE(vg::ProcessHealth, "vg::ProcessHealth")
VACGRASP_DEFINE_MESSAGE(vg::CellTrigger, "vg::CellTrigger")
VACGRASP_DEFINE_MESSAGE(vg::CellStatus, "vg::CellStatus")
VACGRASP_DEFINE_MESSAGE(vg::GripperCommand, "vg::GripperCommand")
#undef VACGRASP_DEFINE_MESSAGE

std::vector<std::string> known_message_types() {
  std::vector<std::string> names;
  for (const auto& [name, text] : detail::schema_texts()) names.push_back(name);
  return names;
}

std::string resolve_message_type(const std::string& name) {
  const auto& texts = detail::schema_texts();
  if (texts.count(name)) return name;
  if (texts.count("vg::" + name)) return "vg::" + name;
  return "";
}

const std::string& message_schema_idl(const std::string& type_name) {
  const auto& texts = detail::schema_texts();
  auto it = texts.find(type_name);
  if (it == texts.end()) {
    throw std::invalid_argument("unknown message type '" + type_name + "'");
  }
  return it->second;
}

}  // namespace vacgrasp
