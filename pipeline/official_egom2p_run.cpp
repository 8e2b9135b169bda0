#include "pipeline/official_egom2p_run.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>

#include "framework/config/config.h"
#include "framework/io/atomic_write.h"
#include "framework/io/module_io.h"
#include "framework/io/torch_file.h"
#include "framework/modality/modality.h"
#include "framework/runtime/error.h"
#include "framework/tokens/token_store.h"
#include "framework/util/text_util.h"
#include "models/official_egom2p.h"
#include "pipeline/pretrain_setup.h"
#include "pipeline/pretrained_model.h"
#include "pipeline/tokenizer_setup.h"

namespace egom2p::pipeline {
namespace fs = std::filesystem;
namespace {

using K = PickleValue::Kind;
constexpr const char* kArgsFile = "official_args.yaml";

const PickleValue& entry(const PickleValue& root, const char* key, const std::string& path) {
  EGOM2P_CHECK(root.is(K::kDict), DataError, "{}: the checkpoint holds a {}, expected a dict with 'model' and 'args'",
               path, root.describe());
  const PickleValue* v = root.get(key);
  if (v) return *v;
  std::vector<std::string> keys;
  for (const auto& [k, value] : root.entries()) keys.push_back(k.is(K::kString) ? k.as_string() : k.describe());
  throw DataError(fmt::format("{}: no '{}' in the checkpoint (it has: {})", path, key, join(keys, ", ")));
}

/// Overrides that give the base profile the checkpoint's architecture and token layouts.
std::vector<std::string> run_overrides(const models::OfficialModel& info, const std::string& out) {
  const models::EgoM2PConfig& c = info.config;
  auto flag = [](bool b) { return std::string(b ? "true" : "false"); };
  std::vector<std::string> o = {"profile=base",
                                "out=" + out,
                                "pretrain.tokens=tokens",
                                fmt::format("model.dim={}", c.dim),
                                fmt::format("model.heads={}", c.heads),
                                fmt::format("model.encoder_layers={}", c.encoder_layers),
                                fmt::format("model.decoder_layers={}", c.decoder_layers),
                                "model.mlp=" + c.mlp,
                                "model.bias=" + flag(c.bias),
                                "model.norm_bias=" + flag(c.norm_bias),
                                "model.context_bias=true",
                                "model.tie_heads=false",
                                fmt::format("model.register_tokens={}", c.register_tokens)};
  return o;
}

/// Where a checkpoint's vocabulary differs from the profile's layout: the codebook to match.
std::vector<std::string> vocabulary_overrides(const Config& config, const models::OfficialModel& info) {
  std::vector<std::string> o;
  for (const auto& m : info.modalities) {
    const TokenLayout layout = config.modality(m.name).layout();
    if (layout.codebook_size == m.vocab_size) continue;
    if (config.modality(m.name).kind() == ModalityKind::kVideo)  // the codebook is the product of the FSQ levels
      o.push_back(fmt::format("modalities.{}.tokenizer.fsq_levels=[{}]", m.name, m.vocab_size));
    else
      o.push_back(fmt::format("modalities.{}.tokenizer.codebook_size={}", m.name, m.vocab_size));
  }
  return o;
}

std::string args_yaml(const PickleValue& args) {
  YAML::Emitter e;
  e << YAML::BeginMap;
  if (args.is(K::kObject) && args.object_state().is(K::kDict))
    for (const auto& [k, v] : args.object_state().entries()) {
      if (!k.is(K::kString)) continue;
      auto scalar = [&](const PickleValue& x, bool& ok) -> std::string {
        ok = true;
        switch (x.kind()) {
          case K::kNone:
            return "null";
          case K::kBool:
            return x.as_bool() ? "true" : "false";
          case K::kInt:
            return std::to_string(x.as_int());
          case K::kFloat: {  // a float stays one when read back (1.0, not 1)
            const double d = x.as_real();
            return std::isfinite(d) && d == std::floor(d) && std::abs(d) < 1e15 ? fmt::format("{:.1f}", d)
                                                                                : fmt::format("{}", d);
          }
          default:
            ok = false;
            return "";
        }
      };
      bool ok = false;
      if (v.is(K::kString)) {
        e << YAML::Key << k.as_string() << YAML::Value << YAML::DoubleQuoted << v.as_string();
      } else if (const std::string s = scalar(v, ok); ok) {
        e << YAML::Key << k.as_string() << YAML::Value;
        if (v.is_none())
          e << YAML::Null;
        else
          e << s;
      } else if (v.is(K::kList) || v.is(K::kTuple)) {
        std::vector<std::string> items;
        for (const PickleValue& x : v.items()) {
          if (x.is(K::kString))
            items.push_back(YAML::Dump(YAML::Node(x.as_string())));
          else if (const std::string s2 = scalar(x, ok); ok)
            items.push_back(s2);
        }
        if (items.size() == v.items().size()) e << YAML::Key << k.as_string() << YAML::Value << YAML::Flow << items;
      }  // other values (numpy scalars, objects) are not kept
    }
  e << YAML::EndMap;
  return std::string(e.c_str()) + "\n";
}

PickleValue pickle_of(const YAML::Node& n) {
  if (n.IsSequence()) {
    std::vector<PickleValue> items;
    for (const auto& x : n) items.push_back(pickle_of(x));
    return PickleValue::list(std::move(items));
  }
  if (n.IsNull()) return PickleValue();
  const std::string s = n.Scalar();
  if (n.Tag() == "!") return PickleValue::string(s);  // quoted
  if (s == "true" || s == "false") return PickleValue::boolean(s == "true");
  try {
    size_t used = 0;
    const long long i = std::stoll(s, &used);
    if (used == s.size()) return PickleValue::integer(i);
    used = 0;
    const double d = std::stod(s, &used);
    if (used == s.size()) return PickleValue::real(d);
  } catch (const std::exception&) {
  }
  return PickleValue::string(s);
}

/// "cam=DIR": the manifest's cam entry names that tokenizer folder (absolute) and its identity;
/// its codebook and grid must be the model's.
void link_tokenizer(TokenManifest& manifest, const std::string& entry, const std::string& checkpoint) {
  const size_t eq = entry.find('=');
  EGOM2P_CHECK(eq != std::string::npos && eq > 0, UsageError, "--tokenizer '{}': expected modality=DIR", entry);
  const std::string name = entry.substr(0, eq), dir = fs::absolute(entry.substr(eq + 1)).string();
  const int64_t m = manifest.modality_index(name);
  EGOM2P_CHECK(m >= 0, UsageError, "--tokenizer {}: {} has no modality {}", entry, checkpoint, name);
  const TrainedTokenizer t = load_trained_tokenizer(dir, c10::Device(c10::kCPU));
  TokenModalityInfo& info = manifest.modalities[static_cast<size_t>(m)];
  EGOM2P_CHECK(t.modality->name() == name && t.modality->layout().codebook_size == info.layout.codebook_size &&
                   t.modality->layout().grid == info.layout.grid,
               DataError, "--tokenizer {}: a {} tokenizer of {} x {} codes; the model's {} has {} x {}", entry,
               t.modality->name(), t.modality->layout().grid_string(), t.modality->layout().codebook_size, name,
               info.layout.grid_string(), info.layout.codebook_size);
  info.tokenizer = dir;
  info.tokenizer_id = t.id;
}

}  // namespace

ImportReport import_official_egom2p(const std::string& checkpoint, const std::string& out,
                                    const std::vector<std::string>& overrides,
                                    const std::vector<std::string>& tokenizers) {
  EGOM2P_CHECK(fs::is_regular_file(checkpoint), IoError, "{}: no such checkpoint", checkpoint);
  const PickleValue root = read_torch_pickle(checkpoint);
  const models::StateDict state = models::state_dict_of(entry(root, "model", checkpoint), checkpoint);
  const PickleValue& args = entry(root, "args", checkpoint);
  const models::OfficialModel info = models::describe_official_model(args, state, checkpoint);
  std::vector<std::string> settings = run_overrides(info, out);
  settings.insert(settings.end(), overrides.begin(), overrides.end());
  Config config = load_config("", settings);
  for (const std::string& o : vocabulary_overrides(config, info)) settings.push_back(o);
  config = load_config("", settings);
  TokenManifest manifest;
  manifest.complete = true;
  manifest.source = checkpoint;
  ImportReport report{info.name, 0, ""};
  for (const auto& m : info.modalities) {
    const TokenLayout layout = config.modality(m.name).layout();
    EGOM2P_CHECK(layout.num_tokens() == m.num_tokens, DataError,
                 "{}: modality {} has {} token positions, the base profile's {} has {} ({})", checkpoint, m.name,
                 m.num_tokens, m.name, layout.num_tokens(), layout.grid_string());
    manifest.modalities.push_back({m.name, layout, "", ""});
    report.modalities += fmt::format("{}{} ({} x {})", report.modalities.empty() ? "" : ", ", m.name,
                                     layout.grid_string(), m.vocab_size);
  }
  for (const std::string& entry : tokenizers) link_tokenizer(manifest, entry, checkpoint);
  models::EgoM2P model = build_model(config, manifest.modalities);
  models::load_official_state(*model, state, checkpoint);
  report.parameters = count_parameters(*model);
  AtomicDir dir(out);
  fs::create_directories(dir.temp_path() / "tokens");
  save_module(*model, (dir.temp_path() / "model.pt").string());
  write_file_atomic(dir.temp_path() / "tokens" / "manifest.yaml", format_token_manifest(manifest));
  write_file_atomic(dir.temp_path() / kArgsFile, args_yaml(args));
  write_file_atomic(dir.temp_path() / "config.yaml", config.dump());
  dir.commit();
  return report;
}

namespace {

/// {'model': the official state, 'args': `fields` with the model's own name, domains and
/// registers}.
void write_official_checkpoint(models::EgoM2PImpl& model, std::vector<std::pair<std::string, PickleValue>> fields,
                               const std::string& name, const std::string& out) {
  std::vector<PickleValue> domains;
  for (const auto& m : model.modalities()) domains.push_back(PickleValue::string("tok_" + m.name));
  std::sort(domains.begin(), domains.end(),
            [](const PickleValue& a, const PickleValue& b) { return a.as_string() < b.as_string(); });
  const std::vector<std::pair<std::string, PickleValue>> model_fields = {
      {"model", PickleValue::string(name)},
      {"in_domains", PickleValue::list(domains)},
      {"out_domains", PickleValue::list(domains)},
      {"all_domains", PickleValue::list(domains)},
      {"num_register_tokens", PickleValue::integer(model.config().register_tokens)}};
  for (const auto& [key, value] : model_fields) {
    const auto it = std::find_if(fields.begin(), fields.end(), [&](const auto& f) { return f.first == key; });
    if (it != fields.end())
      it->second = value;
    else
      fields.emplace_back(key, value);
  }
  PickleValue root = PickleValue::dict();
  root.set_item(PickleValue::string("model"), make_state_dict(models::official_state(model)));
  root.set_item(PickleValue::string("args"), make_namespace(fields));
  write_torch_file(out, root);
}

}  // namespace

std::string export_official_egom2p(const std::string& run, const std::string& out, const std::string& model_name) {
  PretrainedModel pm = load_pretrained(run, c10::Device(c10::kCPU), {});
  const models::EgoM2PConfig& c = pm.model->config();
  std::vector<std::pair<std::string, PickleValue>> fields;
  std::string kept_name;
  const fs::path args_file = fs::path(pm.run) / kArgsFile;
  if (fs::exists(args_file)) {
    const YAML::Node kept = YAML::LoadFile(args_file.string());
    for (const auto& kv : kept) fields.emplace_back(kv.first.as<std::string>(), pickle_of(kv.second));
    if (kept["model"] && kept["model"].IsScalar()) kept_name = kept["model"].Scalar();
  }
  // The imported checkpoint's own name while it still describes the model; else the official one.
  std::string name = model_name;
  if (name.empty()) name = models::official_name_matches(kept_name, c) ? kept_name : models::official_model_name(c);
  write_official_checkpoint(*pm.model, std::move(fields), name, out);
  return name;
}

std::string export_initialized_official_egom2p(const std::string& config_file,
                                               const std::vector<std::string>& overrides, const std::string& out,
                                               const std::string& model_name) {
  const Config config = load_config(config_file, overrides);
  std::vector<TokenModalityInfo> modalities;
  for (const auto& m : config.modalities()) modalities.push_back({m->name(), m->layout(), "", ""});
  std::sort(modalities.begin(), modalities.end(), [](const auto& a, const auto& b) { return a.name < b.name; });
  models::EgoM2P model = build_model(config, modalities);
  const std::string name = model_name.empty() ? models::official_model_name(model->config()) : model_name;
  write_official_checkpoint(*model, {{"dtype", PickleValue::string("bfloat16")}}, name, out);
  return name;
}

}  // namespace egom2p::pipeline
