// Placeholder translation unit so galibr_firmware links before the onboard runtime lands.
namespace galibr::firmware {
const char* daemon_name() { return "galibrd"; }
}  // namespace galibr::firmware
