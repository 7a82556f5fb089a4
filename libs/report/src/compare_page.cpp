#include "nbv/report/compare_page.hpp"

#include <nlohmann/json.hpp>

#include "encode.hpp"
#include "nbv/core/atomic_file.hpp"
#include "nbv/core/error.hpp"
#include "report_assets.hpp"

namespace nbv::report {

void writeComparePage(const std::string& data_json, const std::string& out_html) {
  nlohmann::json data;
  try {
    data = nlohmann::json::parse(data_json);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(out_html, "", std::string("the page data is not valid JSON: ") + e.what());
  }
  if (!data.is_object() || data.value("format", std::string()) != "nbv-compare/1")
    throw InputError(out_html, "format", "the page data is not nbv-compare/1");
  const std::string title = data.value("title", std::string("nbv compare"));
  // The compact dump, not the caller's text: the same data gives the same bytes.
  writeFileAtomically(std::filesystem::absolute(out_html).string(),
                      detail::fillTemplate(detail::compareTemplate(), title, detail::gzip(data.dump())));
}

}  // namespace nbv::report
