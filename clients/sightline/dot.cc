#include "clients/sightline/dot.h"

#include <map>

#include "clients/sightline/topology_arg.h"

namespace sightline::cli {
namespace {

// A DOT quoted string. Labels are escString: a backslash must be doubled or
// it would start an escape such as \N (the node's name).
std::string Quoted(const std::string& text) {
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (c == '\n') {
      out += "\\n";
    } else if (static_cast<unsigned char>(c) < 0x20) {
      out += ' ';
    } else {
      out += c;
    }
  }
  return out + "\"";
}

std::string ObjectLabel(const v1::SceneModel& model, int index) {
  if (index < 0 || index >= model.objects_size()) return "<object " + std::to_string(index) + "?>";
  v1::ObjectRef ref;
  ref.set_type(model.objects(index).type());
  ref.set_id(model.objects(index).id());
  return ObjectRefText(ref);
}

std::string Topology(const v1::SceneModel& model) {
  std::string out =
      "  subgraph cluster_topology {\n"
      "    label=\"relation topology\";\n"
      "    node [shape=ellipse];\n";
  for (int i = 0; i < model.objects_size(); ++i)
    out += "    o" + std::to_string(i) + " [label=" + Quoted(ObjectLabel(model, i)) + "];\n";

  std::map<std::string, std::string> unknown;  // ObjectRefText -> node
  auto node = [&](const v1::ObjectRef& ref) {
    for (int i = 0; i < model.objects_size(); ++i) {
      if (model.objects(i).type() == ref.type() && model.objects(i).id() == ref.id())
        return "o" + std::to_string(i);
    }
    const std::string text = ObjectRefText(ref);
    const auto [it, added] = unknown.try_emplace(text, "x" + std::to_string(unknown.size()));
    if (added) out += "    " + it->second + " [label=" + Quoted(text) + ", style=dashed];\n";
    return it->second;
  };
  for (const v1::Relation& relation : model.topology()) {
    const std::string a = node(relation.a());
    const std::string b = node(relation.b());
    out += "    " + a + " -> " + b + " [dir=none];\n";
  }
  return out + "  }\n";
}

std::string Tree(const v1::SceneModel& model) {
  std::string out =
      "  subgraph cluster_tree {\n"
      "    label=\"ISM tree\";\n"
      "    node [shape=box];\n";
  for (int i = 0; i < model.isms_size(); ++i) {
    const v1::Ism& ism = model.isms(i);
    const int leaves = ism.leaf_count();
    out += "    i" + std::to_string(i) + " [label=" +
           Quoted(ism.name() + "\nreference " + ObjectLabel(model, ism.reference_object()) + "\n" +
                  std::to_string(leaves) + (leaves == 1 ? " leaf" : " leaves")) +
           "];\n";
  }
  for (int i = 0; i < model.isms_size(); ++i) {
    const v1::Ism& ism = model.isms(i);
    for (int m = 0; m < ism.members_size(); ++m) {
      const v1::IsmMember& member = ism.members(m);
      std::string target;
      if (member.node_case() == v1::IsmMember::kSubIsm && member.sub_ism() >= 0 &&
          member.sub_ism() < model.isms_size()) {
        target = "i" + std::to_string(member.sub_ism());
      } else {
        // A leaf appears once per ISM it belongs to, so each member gets its own node.
        target = "m" + std::to_string(i) + "_" + std::to_string(m);
        const bool sub = member.node_case() == v1::IsmMember::kSubIsm;
        const bool known = !sub && member.object() >= 0 && member.object() < model.objects_size();
        const std::string label = sub ? "<ISM " + std::to_string(member.sub_ism()) + "?>"
                                      : ObjectLabel(model, member.object());
        out += "    " + target + " [label=" + Quoted(label) + ", shape=ellipse" +
               (known ? "" : ", style=dashed") + "];\n";
      }
      out += "    i" + std::to_string(i) + " -> " + target + ";\n";
    }
  }
  return out + "  }\n";
}

}  // namespace

std::string FormatModelDot(const v1::SceneModel& model) {
  return "digraph scene_model {\n"
         "  label=" +
         Quoted(model.name() + " version " + std::to_string(model.version())) +
         ";\n"
         "  labelloc=t;\n" +
         Topology(model) + Tree(model) + "}\n";
}

}  // namespace sightline::cli
