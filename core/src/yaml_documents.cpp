// See yaml_documents.hpp.
#include "cropnav/core/yaml_documents.hpp"

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/parser.h>

#include <cctype>
#include <sstream>
#include <vector>

namespace cropnav {
namespace {

// Records where each document starts and where its root node is; the content is not built.
class DocumentStarts final : public YAML::EventHandler {
 public:
  std::vector<YAML::Mark> starts, roots;
  void OnDocumentStart(const YAML::Mark& mark) override {
    starts.push_back(mark);
    roots.push_back(mark);
    root_seen_ = false;
  }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& mark, YAML::anchor_t) override { root(mark); }
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t) override { root(mark); }
  void OnScalar(const YAML::Mark& mark, const std::string&, YAML::anchor_t,
                const std::string&) override {
    root(mark);
  }
  void OnSequenceStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {
    root(mark);
  }
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {
    root(mark);
  }
  void OnMapEnd() override {}

 private:
  bool root_seen_ = false;
  void root(const YAML::Mark& mark) {
    if (!root_seen_ && !roots.empty()) roots.back() = mark;
    root_seen_ = true;
  }
};

}  // namespace

YAML::Node load_first_yaml_document(const std::string& text,
                                    std::optional<YAML::Mark>& second_document) {
  second_document.reset();
  YAML::Node first = YAML::Load(text);  // one document only: no loop
  std::istringstream stream(text);
  YAML::Parser parser(stream);
  DocumentStarts handler;
  // At most three documents are walked: a parser stuck on a token starts every further
  // "document" at that same token, which a real document never does.
  for (int i = 0; i < 3 && parser.HandleNextDocument(handler); ++i) {
    const std::size_t n = handler.starts.size();
    if (n >= 2 && handler.starts[n - 1].pos == handler.starts[n - 2].pos) {
      const YAML::Mark& at = handler.starts[n - 1];
      const unsigned char c =
          at.pos >= 0 && static_cast<std::size_t>(at.pos) < text.size() ? text[at.pos] : 0;
      throw YAML::ParserException(at, std::isgraph(c)
                                          ? std::string("unexpected '") + static_cast<char>(c) + "'"
                                          : std::string("unexpected token"));
    }
  }
  if (handler.roots.size() >= 2) second_document = handler.roots[1];
  return first;
}

}  // namespace cropnav
