// Fuzz target: Fast DDS XML profile text -> loadProfileSet and summarizeProfileSet, the entry
// points every program goes through. The text is written to a file per input (loadProfileSet
// reads a path). Fast DDS keeps what it loaded in the global XMLProfileManager and skips a file
// name it has seen, so every input starts from an empty manager.
// The set names tried are the profile_name values of the input that have a ".writer" and a
// ".reader" beside them (at most four), and one name the file does not define.
// Properties: a refused file or set throws ProfileError naming the file first.
// Fast DDS's parser itself is a Debian binary without coverage instrumentation: libFuzzer is
// guided only by our code and the generated code compiled here.

#include <cstddef>
#include <cstdint>
#include <fastdds/dds/log/Log.hpp>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include "coop/middleware/fastdds_compat.hpp"
#include "coop/middleware/profiles.hpp"
#include "fuzz_support.hpp"

namespace {

// The sets an input declares, for the loader to look up.
std::vector<std::string> declaredSets(const std::string& text) {
  static const std::regex attribute("profile_name\\s*=\\s*\"([^\"]{1,64})\"");
  std::set<std::string> names;
  for (std::sregex_iterator it(text.begin(), text.end(), attribute), end; it != end; ++it) {
    names.insert((*it)[1].str());
  }
  std::vector<std::string> sets;
  for (const std::string& n : names) {
    if (sets.size() < 4 && names.count(n + ".writer") != 0 && names.count(n + ".reader") != 0) {
      sets.push_back(n);
    }
  }
  sets.push_back("coop_fuzz_undefined_set");
  return sets;
}

bool silenceFastDdsLog() {
  // Fast DDS logs every rejected element; the fuzzer's own output is what matters here.
  eprosima::fastdds::dds::Log::ClearConsumers();
  eprosima::fastdds::dds::Log::SetVerbosity(eprosima::fastdds::dds::Log::Kind::Error);
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const bool silenced = silenceFastDdsLog();
  static const coop::fuzz::ScratchDirectory dir;
  (void)silenced;
  const std::string path = (dir.path() / "profiles.xml").string();
  coop::fuzz::writeFile(path, data, size);
  coop::dds::compat::forgetLoadedProfiles();
  const std::string text(reinterpret_cast<const char*>(data), size);
  for (const std::string& set : declaredSets(text)) {
    const coop::dds::ProfileSelection selection(path, set);
    try {
      coop::dds::loadProfileSet(selection);
      // A depth or deadline out of range is the caller's to refuse (handshake.cpp does).
      (void)coop::dds::summarizeProfileSet(selection);
    } catch (const coop::dds::ProfileError& e) {
      coop::fuzz::requireNamesFile(e.what(), path);
    }
  }
  return 0;
}
