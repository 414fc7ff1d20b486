// The built-in agents' parameter tables (agent/agent_params.h): every double field of each
// Params struct, by its name, in the struct's order; the wiping agent's less the three its task
// sets from the scenario's wiping block and the detection (strip_length_m, press_force_N,
// pad_half_width_m).
#include "agent/agent_params.h"

#include <stdexcept>

#include "agent/insertion_agent.h"
#include "agent/lego_agent.h"
#include "agent/open_loop_agent.h"
#include "agent/wiping_agent.h"

namespace kpam2 {

ParamFields Fields(InsertionAgentParams& p) {
  return {
      {"tare_s", &p.tare_s},
      {"settle_s", &p.settle_s},
      {"tilt_rad", &p.tilt_rad},
      {"tilt_time_s", &p.tilt_time_s},
      {"back_off_m", &p.back_off_m},
      {"approach_speed_mps", &p.approach_speed_mps},
      {"contact_speed_mps", &p.contact_speed_mps},
      {"slow_zone_m", &p.slow_zone_m},
      {"contact_force_N", &p.contact_force_N},
      {"max_free_depth_m", &p.max_free_depth_m},
      {"press_force_N", &p.press_force_N},
      {"lateral_push_N", &p.lateral_push_N},
      {"slide_damping", &p.slide_damping},
      {"slide_yaw_stiffness", &p.slide_yaw_stiffness},
      {"stall_window_s", &p.stall_window_s},
      {"stall_distance_m", &p.stall_distance_m},
      {"slide_max_m", &p.slide_max_m},
      {"dip_seat_m", &p.dip_seat_m},
      {"entry_drop_m", &p.entry_drop_m},
      {"lift_m", &p.lift_m},
      {"lift_time_s", &p.lift_time_s},
      {"probe_step_m", &p.probe_step_m},
      {"probe_yaw_step_rad", &p.probe_yaw_step_rad},
      {"probe_rounds", &p.probe_rounds},
      {"probe_back_m", &p.probe_back_m},
      {"probe_slide_max_m", &p.probe_slide_max_m},
      {"rotate_rate_rad_s", &p.rotate_rate_rad_s},
      {"overshoot_rad", &p.overshoot_rad},
      {"rotate_stiffness", &p.rotate_stiffness},
      {"side_stiffness", &p.side_stiffness},
      {"rotate_yaw_stiffness", &p.rotate_yaw_stiffness},
      {"rotate_lateral_N", &p.rotate_lateral_N},
      {"rotate_press_N", &p.rotate_press_N},
      {"adm_stiffness", &p.adm_stiffness},
      {"adm_gain_tilt", &p.adm_gain_tilt},
      {"adm_gain_yaw", &p.adm_gain_yaw},
      {"adm_deadband_Nm", &p.adm_deadband_Nm},
      {"adm_max_dev_rad", &p.adm_max_dev_rad},
      {"torque_filter_s", &p.torque_filter_s},
      {"entry_depth_m", &p.entry_depth_m},
      {"insert_force_N", &p.insert_force_N},
      {"insert_damping", &p.insert_damping},
      {"insert_lateral_N", &p.insert_lateral_N},
      {"lateral_depth_m", &p.lateral_depth_m},
      {"target_depth_m", &p.target_depth_m},
      {"stall_time_s", &p.stall_time_s},
      {"stall_progress_m", &p.stall_progress_m},
      {"wiggle_rad", &p.wiggle_rad},
      {"wiggle_hz", &p.wiggle_hz},
      {"wiggle_yaw_rad", &p.wiggle_yaw_rad},
      {"wiggle_yaw_hz", &p.wiggle_yaw_hz},
      {"wiggle_ramp_s", &p.wiggle_ramp_s},
      {"wiggle_stiffness", &p.wiggle_stiffness},
      {"wiggle_yaw_stiffness", &p.wiggle_yaw_stiffness},
      {"wiggle_force_N", &p.wiggle_force_N},
      {"floor_time_s", &p.floor_time_s},
      {"floor_min_depth_m", &p.floor_min_depth_m},
      {"stiff_rot", &p.stiff_rot},
      {"stiff_trans", &p.stiff_trans},
      {"damp_rot", &p.damp_rot},
      {"damp_trans", &p.damp_trans},
      {"soft_rot", &p.soft_rot},
      {"soft_damp_rot", &p.soft_damp_rot},
      {"yaw_stiffness", &p.yaw_stiffness},
      {"force_axis_damping", &p.force_axis_damping},
      {"anchor_trans", &p.anchor_trans},
  };
}

ParamFields Fields(LegoAgentParams& p) {
  return {
      {"tare_s", &p.tare_s},
      {"level_time_s", &p.level_time_s},
      {"approach_speed_mps", &p.approach_speed_mps},
      {"contact_speed_mps", &p.contact_speed_mps},
      {"stud_height_m", &p.stud_height_m},
      {"slow_zone_m", &p.slow_zone_m},
      {"contact_force_N", &p.contact_force_N},
      {"max_free_depth_m", &p.max_free_depth_m},
      {"test_force_N", &p.test_force_N},
      {"test_time_s", &p.test_time_s},
      {"low_contact_m", &p.low_contact_m},
      {"nudge_m", &p.nudge_m},
      {"nudge_time_s", &p.nudge_time_s},
      {"nudge_moved_m", &p.nudge_moved_m},
      {"drop_m", &p.drop_m},
      {"dip_m", &p.dip_m},
      {"settle_time_s", &p.settle_time_s},
      {"settle_yaw_rad", &p.settle_yaw_rad},
      {"settle_yaw_hz", &p.settle_yaw_hz},
      {"settle_yaw_stiffness", &p.settle_yaw_stiffness},
      {"settle_every_s", &p.settle_every_s},
      {"search_force_N", &p.search_force_N},
      {"search_pitch_m", &p.search_pitch_m},
      {"search_speed_mps", &p.search_speed_mps},
      {"search_radius_m", &p.search_radius_m},
      {"search_stiffness", &p.search_stiffness},
      {"press_force_N", &p.press_force_N},
      {"press_lateral_stiffness", &p.press_lateral_stiffness},
      {"press_tilt_stiffness", &p.press_tilt_stiffness},
      {"press_yaw_stiffness", &p.press_yaw_stiffness},
      {"press_damp_rot", &p.press_damp_rot},
      {"stall_window_s", &p.stall_window_s},
      {"stall_distance_m", &p.stall_distance_m},
      {"press_sweep_after_s", &p.press_sweep_after_s},
      {"press_max_s", &p.press_max_s},
      {"force_axis_damping", &p.force_axis_damping},
      {"soft_trans", &p.soft_trans},
      {"soft_tilt", &p.soft_tilt},
      {"soft_damp_rot", &p.soft_damp_rot},
      {"soft_yaw", &p.soft_yaw},
      {"search_yaw", &p.search_yaw},
      {"stiff_rot", &p.stiff_rot},
      {"stiff_trans", &p.stiff_trans},
      {"damp_rot", &p.damp_rot},
      {"damp_trans", &p.damp_trans},
  };
}

ParamFields Fields(WipingAgentParams& p) {
  return {
      {"start_gap_m", &p.start_gap_m},
      {"tare_s", &p.tare_s},
      {"move_time_s", &p.move_time_s},
      {"tilt_rad", &p.tilt_rad},
      {"hold_s", &p.hold_s},
      {"level_time_s", &p.level_time_s},
      {"approach_speed_mps", &p.approach_speed_mps},
      {"contact_speed_mps", &p.contact_speed_mps},
      {"slow_zone_m", &p.slow_zone_m},
      {"contact_force_N", &p.contact_force_N},
      {"max_free_depth_m", &p.max_free_depth_m},
      {"press_ramp_s", &p.press_ramp_s},
      {"press_settle_s", &p.press_settle_s},
      {"open_press_depth_m", &p.open_press_depth_m},
      {"force_gain", &p.force_gain},
      {"force_correction_max_N", &p.force_correction_max_N},
      {"lateral_force_N", &p.lateral_force_N},
      {"register_max_s", &p.register_max_s},
      {"register_stall_s", &p.register_stall_s},
      {"register_stall_m", &p.register_stall_m},
      {"wipe_speed_mps", &p.wipe_speed_mps},
      {"wipe_ramp_s", &p.wipe_ramp_s},
      {"lift_m", &p.lift_m},
      {"lift_time_s", &p.lift_time_s},
      {"settle_s", &p.settle_s},
      {"stiff_rot", &p.stiff_rot},
      {"stiff_trans", &p.stiff_trans},
      {"damp_rot", &p.damp_rot},
      {"damp_trans", &p.damp_trans},
      {"tangent_rot", &p.tangent_rot},
      {"tangent_damp_rot", &p.tangent_damp_rot},
      {"yaw_rot", &p.yaw_rot},
      {"adm_gain", &p.adm_gain},
      {"adm_deadband_Nm", &p.adm_deadband_Nm},
      {"adm_max_dev_rad", &p.adm_max_dev_rad},
      {"adm_lead_max_rad", &p.adm_lead_max_rad},
      {"torque_filter_s", &p.torque_filter_s},
      {"force_axis_damping", &p.force_axis_damping},
  };
}

ParamFields Fields(OpenLoopAgentParams& p) {
  return {
      {"align_time_s", &p.align_time_s},
      {"descend_speed_mps", &p.descend_speed_mps},
      {"target_depth_m", &p.target_depth_m},
      {"settle_s", &p.settle_s},
      {"stiff_rot", &p.stiff_rot},
      {"stiff_trans", &p.stiff_trans},
      {"damp_rot", &p.damp_rot},
      {"damp_trans", &p.damp_trans},
  };
}
NamedParams Values(const ParamFields& fields) {
  NamedParams out;
  out.reserve(fields.size());
  for (const ParamField& f : fields) out.emplace_back(f.name, *f.value);
  return out;
}

void Apply(const NamedParams& values, const ParamFields& fields) {
  for (const auto& [name, value] : values) {
    bool found = false;
    for (const ParamField& f : fields) {
      if (name == f.name) {
        *f.value = value;
        found = true;
        break;
      }
    }
    if (!found) throw std::invalid_argument("no agent parameter \"" + name + "\"");
  }
}

}  // namespace kpam2
