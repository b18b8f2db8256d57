#pragma once
// Grounded haptic devices through their vendors' SDKs (docs/devices.md). The adapters are
// compiled only where the SDK is installed; have_virtuose()/have_dhd() say whether they are.
#include <memory>

#include "nudge/hw/master_device.hpp"

namespace nudge::devices {

bool have_virtuose() noexcept;
bool have_dhd() noexcept;
// Throw std::runtime_error when the adapter was not compiled in.
std::unique_ptr<hw::MasterDevice>
make_virtuose_device();                               // options: address, clutch_button, gripper_button, force_factor
std::unique_ptr<hw::MasterDevice> make_dhd_device();  // options: clutch_button, gripper_button, workspace_scale

}  // namespace nudge::devices
