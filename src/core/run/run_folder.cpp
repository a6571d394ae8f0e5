#include "coop/core/run/run_folder.hpp"

#include <nlohmann/json.hpp>

#include "coop/generated/run_folder_declaration.hpp"

namespace coop {
namespace {

const nlohmann::json& declaration() {
  static const nlohmann::json parsed = nlohmann::json::parse(generated::kRunFolderDeclaration);
  return parsed;
}

// The values of one of a column's lists: its own words, or "joints" for 1 to the joint count.
std::vector<std::string> listValues(const nlohmann::json& values, std::size_t joints) {
  std::vector<std::string> out;
  if (values.is_string() && values.get<std::string>() == "joints") {
    for (std::size_t j = 1; j <= joints; ++j) {
      out.push_back(std::to_string(j));
    }
    return out;
  }
  for (const nlohmann::json& v : values) {
    out.push_back(v.get<std::string>());
  }
  return out;
}

std::string replaced(std::string name, const std::string& placeholder, const std::string& value) {
  const std::string key = "{" + placeholder + "}";
  for (std::size_t at = name.find(key); at != std::string::npos; at = name.find(key, at)) {
    name.replace(at, key.size(), value);
    at += value.size();
  }
  return name;
}

// Every name of one column template, its lists nested in order (the last innermost).
void expand(const std::string& name, const nlohmann::json& lists, std::size_t depth,
            std::size_t joints, std::vector<std::string>& out) {
  if (depth == lists.size()) {
    out.push_back(name);
    return;
  }
  const nlohmann::json& list = lists[depth];
  const std::string placeholder = list[0].get<std::string>();
  for (const std::string& value : listValues(list[1], joints)) {
    expand(replaced(name, placeholder, value), lists, depth + 1, joints, out);
  }
}

void expandColumn(const nlohmann::json& column, const std::string& agent, std::size_t joints,
                  std::vector<std::string>& out) {
  const std::string name = replaced(column.at("name").get<std::string>(), "agent", agent);
  expand(name, column.value("lists", nlohmann::json::array()), 0, joints, out);
}

}  // namespace

int runFolderVersion() {
  return declaration().at("version").get<int>();
}

const std::string& runFolderVersionKey() {
  static const std::string key = declaration().at("summary").at("version_key").get<std::string>();
  return key;
}

std::vector<std::string> timeseriesColumns(std::size_t agents, std::size_t joints) {
  const nlohmann::json& columns = declaration().at("timeseries").at("columns");
  std::vector<std::string> out;
  for (const nlohmann::json& c : columns) {
    if (!c.value("per_agent", false)) {
      expandColumn(c, "", joints, out);
    }
  }
  for (std::size_t i = 1; i <= agents; ++i) {
    for (const nlohmann::json& c : columns) {
      if (c.value("per_agent", false)) {
        expandColumn(c, std::to_string(i), joints, out);
      }
    }
  }
  return out;
}

}  // namespace coop
