// console_printer: prints every sample of its input topics on standard output.
//
// Input ports:
//   in (any type; several topics allowed: `inputs: {in: [/a, /b]}`)
// Parameters:
//   format        summary | text | yaml | json (default summary: one line per
//                 grasp for GraspCommand, the state, level, cup vacuum and fault
//                 for VacuumStatus, a short line for other types)
//   max_elements  sequence items shown in text/yaml/json (default 8; 0 = all)
#include <vacgrasp/cdr/cdr.hpp>
#include <vacgrasp/component.hpp>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>

namespace {

std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

std::string summarize(const vacgrasp::RawSample& s) {
  std::ostringstream out;
  if (s.type_name == "vg::GraspCommand") {
    vg::GraspCommand m;
    vacgrasp::deserialize_message(s.cdr, m);
    out << s.topic << " seq " << m.header().seq() << ": " << m.grasps().size() << " grasp(s), pick order "
        << m.pick_order();
    for (const auto& g : m.grasps()) {
      out << "\n  #" << g.rank() << " object " << g.object_id() << ": ";
      if (!g.feasible()) {
        out << "NOT FEASIBLE: " << g.reason();
        continue;
      }
      const auto& p = g.tcp_in_rcs().position();
      out << "TCP (" << fixed(p.x(), 4) << ", " << fixed(p.y(), 4) << ", " << fixed(p.z(), 4) << ") m rcs, yaw "
          << fixed(g.yaw_rad() * 180.0 / M_PI, 1) << " deg, F_v,min " << fixed(g.vacuum_force_min_n(), 3)
          << " N/cup, level " << g.vacuum_level().name() << " (" << fixed(g.vacuum_level().pressure_bar(), 2)
          << " bar, " << fixed(g.vacuum_level().force_n(), 2) << " N), " << g.solver() << " "
          << fixed(g.solve_ms(), 2) << " ms";
    }
  } else if (s.type_name == "vg::ObjectEstimate") {
    vg::ObjectEstimate m;
    vacgrasp::deserialize_message(s.cdr, m);
    out << s.topic << " seq " << m.header().seq() << ": " << m.objects().size() << " object(s)"
        << (m.status().empty() ? "" : " (" + m.status() + ")") << ", " << fixed(m.perception_ms(), 1) << " ms";
    for (const auto& o : m.objects()) {
      const auto& d = o.dimensions_m();
      out << "\n  object " << o.id() << ": " << fixed(d.x() * 100, 1) << " x " << fixed(d.y() * 100, 1) << " x "
          << fixed(d.z() * 100, 1) << " cm, " << fixed(o.mass_kg() * 1000, 0) << " g (" << o.material() << "), "
          << o.point_count() << " points";
    }
  } else if (s.type_name == "vg::VacuumStatus") {
    static const char* const kStates[] = {"IDLE", "EVACUATING", "HOLDING", "RELEASED", "FAULT"};
    vg::VacuumStatus m;
    vacgrasp::deserialize_message(s.cdr, m);
    const auto state = static_cast<std::size_t>(m.state());
    out << s.topic << " seq " << m.header().seq() << ": " << (state < 5 ? kStates[state] : "state ?");
    if (!m.commanded_level().empty())
      out << ", level " << m.commanded_level() << " (" << fixed(m.commanded_pressure_bar(), 3) << " bar)";
    out << ", cups " << fixed(m.cup_pressure_bar()[0], 3) << " / " << fixed(m.cup_pressure_bar()[1], 3)
        << " bar, seal " << (m.seal_ok()[0] ? "ok" : "no") << "/" << (m.seal_ok()[1] ? "ok" : "no")
        << (m.part_present() ? ", part present" : "");
    if (m.fault_code() != 0) out << ", fault " << m.fault_code() << ": " << m.fault_text();
  } else if (s.type_name == "vg::PointCloud") {
    vg::PointCloud m;
    vacgrasp::deserialize_message(s.cdr, m);
    out << s.topic << " seq " << m.header().seq() << ": cloud " << m.width() << " x " << m.height() << ", "
        << s.cdr.size() << " bytes";
  } else {
    out << s.topic << " [" << s.type_name << "] " << s.cdr.size() << " bytes";
  }
  return out.str();
}

class ConsolePrinter : public vacgrasp::Component {
 public:
  explicit ConsolePrinter(vacgrasp::Context& ctx)
      : format_(ctx.params().get_string("format", "summary", {"summary", "text", "yaml", "json"})),
        max_elements_(static_cast<std::size_t>(
            ctx.params().get_int("max_elements", 8, vacgrasp::Bounds::non_negative()))) {
    ctx.raw_input("in", [this](const vacgrasp::RawSample& s) { print(s); });
  }

 private:
  void print(const vacgrasp::RawSample& s) {
    std::string text;
    if (format_ == "summary") {
      text = summarize(s) + "\n";
    } else {
      // The schema-driven printer of topic echo and bag echo: every type, from its IDL.
      vacgrasp::cdr::PrintOptions options;
      options.max_elements = max_elements_;
      options.style = format_ == "json" ? vacgrasp::cdr::Style::Json : vacgrasp::cdr::Style::Yaml;
      std::ostringstream out;
      vacgrasp::cdr::print_message(schemas_.root(s.type_name, vacgrasp::message_schema_idl(s.type_name)), s.cdr.data(),
                                   s.cdr.size(), out, options);
      text = format_ == "json" ? out.str() + "\n" : "# " + s.topic + "\n" + out.str() + "---\n";
    }
    std::cout << text << std::flush;
  }

  vacgrasp::cdr::SchemaCache schemas_;

  std::string format_;
  std::size_t max_elements_;
};

}  // namespace

VACGRASP_PLUGIN(ConsolePrinter, "console_printer", "Prints the samples of any topic on standard output")
