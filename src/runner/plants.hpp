#pragma once
// Every plant type the model entries build, made into one variant. The list is generated
// from the model entries (rtmanip_plant_list.hpp, cmake/RtmanipRunner.cmake): an entry adds
// its plant with RTMANIP_INSTANTIATE_RUN(<type>), and the runner names none. A model entry
// builds one alternative; a controller entry visits the variant and instantiates its loop
// for every alternative that offers what it needs (core/concepts.hpp). Every alternative
// costs every controller entry one more instantiation (docs/building.md).
// std::monostate is "no plant yet".
#include <variant>

#include "rtmanip_plant_list.hpp"

namespace rtmanip::cli {

// std::monostate first: the variant is default-constructible whatever the plants are.
#define RTMANIP_PLANT_ALTERNATIVE(...) , __VA_ARGS__
using PlantVariant = std::variant<std::monostate RTMANIP_PLANTS(RTMANIP_PLANT_ALTERNATIVE)>;
#undef RTMANIP_PLANT_ALTERNATIVE

}  // namespace rtmanip::cli
