#include <zip.h>

#include <filesystem>

#include "hilsim/fmu_export/package.hpp"
#include "hilsim/models/fmi_dialect.hpp"

namespace hilsim::fmu_export {

namespace fs = std::filesystem;

void write_fmu(const std::string& path, const ExportedPart& part, const PartSpec& spec, const FmuInfo& info,
               const std::string& runtime) {
  if (!fs::is_regular_file(runtime))
    throw ExportError("the FMU binary " + runtime + " is missing: build hilsim (cmake --build build) first");
  const std::string xml = model_description_xml(part, info);
  const std::string resource = part_resource_text({spec, info.token});
  const std::string binary = std::string("binaries/") + fmi::linux_platform(info.fmi_version) + "/" +
                             info.model_identifier + ".so";

  // Written next to the target and renamed over it: a failed export leaves no half FMU.
  const std::string partial = path + ".partial";
  int error = 0;
  zip_t* zip = zip_open(partial.c_str(), ZIP_CREATE | ZIP_TRUNCATE, &error);
  if (!zip) {
    zip_error_t e;
    zip_error_init_with_code(&e, error);
    const std::string why = zip_error_strerror(&e);
    zip_error_fini(&e);
    throw ExportError("cannot write " + partial + ": " + why);
  }
  auto fail = [&](const std::string& what) {
    const std::string why = zip_strerror(zip);
    zip_discard(zip);
    std::error_code ignored;
    fs::remove(partial, ignored);
    throw ExportError("cannot write " + path + ": " + what + ": " + why);
  };
  auto add_text = [&](const std::string& name, const std::string& text) {
    zip_source_t* src = zip_source_buffer(zip, text.data(), text.size(), 0);
    if (!src || zip_file_add(zip, name.c_str(), src, ZIP_FL_OVERWRITE | ZIP_FL_ENC_UTF_8) < 0) {
      if (src) zip_source_free(src);
      fail(name);
    }
  };
  add_text("modelDescription.xml", xml);
  add_text(std::string("resources/") + kPartResource, resource);
  zip_source_t* so = zip_source_file(zip, runtime.c_str(), 0, -1);
  if (!so || zip_file_add(zip, binary.c_str(), so, ZIP_FL_OVERWRITE) < 0) {
    if (so) zip_source_free(so);
    fail(binary);
  }
  // The texts above are read when the archive is closed: they live until here.
  if (zip_close(zip) < 0) fail("closing the archive");
  std::error_code ec;
  fs::rename(partial, path, ec);
  if (ec) throw ExportError("cannot write " + path + ": " + ec.message());
}

}  // namespace hilsim::fmu_export
