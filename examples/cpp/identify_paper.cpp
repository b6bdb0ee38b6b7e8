// The smallest complete use of cfid from C++: compile the paper's hypotheses, then identify its
// vertex-face reading. Usage: identify_paper EXAMPLES_PAPER_DIR

#include <iostream>
#include <string>

#include <cfid/common/error.hpp>
#include <cfid/io/hypotheses.hpp>
#include <cfid/io/sensor.hpp>
#include <cfid/offline/library.hpp>
#include <cfid/online/identify.hpp>

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: identify_paper EXAMPLES_PAPER_DIR\n";
    return 2;
  }
  const std::string dir = argv[1];
  try {
    // Offline, once: exact face forms.
    const cfid::Library library = cfid::CompileLibrary(cfid::LoadHypotheses(dir + "/hypotheses.json"));

    // Online: the Identifier is fixed and shared; each thread has its own Workspace.
    const cfid::Identifier identifier(library, {}, cfid::LoadSensorModel(dir + "/sensor-vertex-face.json"));
    cfid::Workspace workspace(identifier);
    const cfid::Wrench g_S =
        (cfid::Wrench() << 0.2225, 0.5607, -17.1993, 73.5517, 20.3376, 3.1301).finished();
    const cfid::IdentifyResult& result = cfid::Identify(identifier, workspace, g_S);

    std::cout << cfid::to_string(result.identify_case) << " "
              << identifier.name(result.ranked.front().hypothesis) << "\n";
    // The larger formations that contain the answer's cone and explain the reading too.
    std::cout << "  also consistent:";
    for (std::size_t j : result.also_consistent) std::cout << " " << identifier.name(j);
    std::cout << "\n";
    // The default method (specific) gives every formation a posterior confidence.
    for (const cfid::HypothesisResult& h : result.ranked) {
      std::cout << "  " << identifier.name(h.hypothesis) << " dimension=" << h.dimension
                << " d_noise=" << *h.d_noise << " confidence=" << *h.confidence << "\n";
    }
  } catch (const cfid::Error& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
