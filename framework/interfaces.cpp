// Home of the registries of the framework's plugin interfaces (one static each, in this library).
#include "framework/dataset_adapter.h"
#include "framework/sampler.h"

namespace egom2p {

template class Registry<DatasetAdapter>;
template class Registry<Sampler>;

}  // namespace egom2p
