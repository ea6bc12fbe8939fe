"""Writes the bad-input catalogue from scenarios/case_b_nofault.ron, scenarios/case_a.ron and
scenarios/phold_small.ron (each file: one defect). Re-run after a change to those scenarios:

    python3 tests/bad_inputs/make.py

tests/tests/it/bad_inputs.rs checks every *.ron here: exit 3, a positioned or field-path
message, no panic, no trace written, and the message pinned in golden/bad_inputs/.
"""
import os
here = os.path.dirname(os.path.abspath(__file__))
root = os.path.dirname(os.path.dirname(here))
base = open(os.path.join(root, "scenarios", "case_b_nofault.ron")).read()
phold = open(os.path.join(root, "scenarios", "phold_small.ron")).read()
mission = open(os.path.join(root, "scenarios", "case_a.ron")).read()

def sub(text, old, new, count=1):
    assert old in text, old
    return text.replace(old, new, count)

B = base
cases = {}
def case(name, text):
    assert name not in cases
    cases[name] = text

# Syntax and truncation.
case("syntax_missing_comma", sub(B, "seed: 1,", "seed: 1"))
case("syntax_unclosed_paren", sub(B, "(start_s: 400.0, end_s: 410.0)", "(start_s: 400.0, end_s: 410.0"))
case("syntax_stray_token", sub(B, "duration_s: 1150.0,", "duration_s: 1150.0 %,"))
# Cut inside the member list of the formation (line 23), a fixed place in the structure, so that
# editing a comment of the scenario does not move the pinned error position.
cut = B.index("members: [1, 2,") + len("members: [1, 2,")
case("truncated_half", B[:cut])
case("truncated_one_char", B[:-3])
case("empty_file", "")
# Unknown fields and wrong types.
case("unknown_top_level_field", sub(B, "seed: 1,", "seed: 1,\n    seeds: 2,"))
case("unknown_plant_field", sub(B, "        formations: [", "        plant: (mass: 2.0),\n        formations: ["))
case("unknown_detection_field", sub(B, "dafd: (threshold_m: 0.2900),", "dafd: (threshold_m: 0.2900, gain: 2.0),"))
case("unknown_world_variant", sub(B, "world: Airships(", "world: Blimps("))
case("wrong_type_seed_string", sub(B, "seed: 1,", 'seed: "one",'))
case("wrong_type_speed_bool", sub(B, "speed_mps: 0.8,", "speed_mps: true,"))
case("wrong_type_members_map", sub(B, "members: [1, 2, 3, 4, 5, 6, 7, 8, 9],", "members: {1: 2},"))
# Non-physical values.
case("mass_zero", sub(B, "        formations: [", "        plant: (mass_kg: 0.0),\n        formations: ["))
case("mass_negative", sub(B, "        formations: [", "        plant: (mass_kg: -2.0),\n        formations: ["))
case("inertia_zero", sub(B, "        formations: [", "        plant: (inertia_pitch_kgm2: 0.0),\n        formations: ["))
case("step_zero", sub(B, "step_ms: 10.0", "step_ms: 0.0"))
case("speed_nan", sub(B, "speed_mps: 0.8,", "speed_mps: NaN,"))
case("speed_inf", sub(B, "speed_mps: 0.8,", "speed_mps: inf,"))
case("huge_exponent", sub(B, "range_m: 3.0, los_deg: 0.0),\n                    (follower: 3", "range_m: 3.0e400, los_deg: 0.0),\n                    (follower: 3"))
case("duration_negative", sub(B, "duration_s: 1150.0,", "duration_s: -1.0,"))
case("altitude_negative", sub(B, "altitude_m: 5.0,", "altitude_m: -5.0,"))
case("buoyancy_ratio_above_one", sub(B, "        formations: [", "        plant: (buoyancy_ratio: 1.5),\n        formations: ["))
case("dispersion_above_polytope", sub(B, "        formations: [", "        plant: (dispersion_pct: 25.0),\n        formations: ["))
case("envelope_radius_negative", sub(B, "        formations: [", "        plant: (envelope_radius_m: -0.5),\n        formations: ["))
case("collision_damage_above_one", sub(B, "        formations: [", "        plant: (on_collision: Damage(buoyancy_loss: 1.5)),\n        formations: ["))
case("envelopes_touch_at_start", sub(B, "        formations: [", "        plant: (envelope_radius_m: 2.0),\n        formations: ["))
# Time settings.
case("step_not_dividing_sample", sub(B, "step_ms: 10.0", "step_ms: 30.0"))
case("network_period_zero", sub(B, "network_period_samples: 5", "network_period_samples: 0"))
case("network_period_fraction", sub(B, "network_period_samples: 5", "network_period_samples: 2.5"))
case("sample_overflowing", sub(B, "sample_ms: 100.0", "sample_ms: 1.0e30"))
# Graphs and ids.
case("edge_unknown_vehicle", sub(B, "(follower: 9, leader: 8,", "(follower: 9, leader: 12,"))
case("edge_self_loop", sub(B, "(follower: 9, leader: 8,", "(follower: 9, leader: 9,"))
case("edge_duplicate", sub(B, "(follower: 9, leader: 8, range_m: 3.0, los_deg: 0.0),", "(follower: 9, leader: 8, range_m: 3.0, los_deg: 0.0),\n                    (follower: 9, leader: 8, range_m: 3.0, los_deg: 0.0),"))
case("follower_chain_without_leader", sub(sub(B, "(follower: 2, leader: 1,", "(follower: 2, leader: 3,"), "(follower: 3, leader: 2,", "(follower: 3, leader: 2,"))
case("leader_follows_someone", sub(B, "(follower: 2, leader: 1,", "(follower: 1, leader: 2,"))
case("leader_not_member", sub(B, "leader: 1,\n", "leader: 10,\n"))
case("vehicle_id_duplicate", sub(B, "members: [1, 2, 3, 4, 5, 6, 7, 8, 9],", "members: [1, 2, 3, 4, 5, 6, 7, 8, 9, 9],"))
case("monitor_indegree_below_2", sub(sub(B, "dafd: (threshold_m: 0.2900),", "dafd: (threshold_m: 0.2900), dnfd: (monitors: [3, 7]),"), "        network: (", "        network: (enabled: false,"))
case("monitor_is_a_leader", sub(B, "dafd: (threshold_m: 0.2900),", "dafd: (threshold_m: 0.2900), dnfd: (monitors: [1]),"))
# Faults.
case("fault_unknown_vehicle", sub(B, "        network: (", "        faults: [(vehicle: 12, motor: 1, kind: Float, onset_s: 100.0)],\n        network: ("))
case("fault_unknown_motor", sub(B, "        network: (", "        faults: [(vehicle: 2, motor: 5, kind: Float, onset_s: 100.0)],\n        network: ("))
case("fault_before_zero", sub(B, "        network: (", "        faults: [(vehicle: 2, motor: 1, kind: Float, onset_s: -1.0)],\n        network: ("))
case("fault_after_end", sub(B, "        network: (", "        faults: [(vehicle: 2, motor: 1, kind: Float, onset_s: 5000.0)],\n        network: ("))
case("fault_buoyancy_fraction", sub(B, "        network: (", "        faults: [(vehicle: 2, kind: BuoyancyLossSudden(fraction: 1.5), onset_s: 100.0)],\n        network: ("))
# Faults drawn per seed: every point of a distribution's support is checked.
def fault(vehicle="2", kind="HardOver(force_n: 2.0)", onset="100.0"):
    return sub(B, "        network: (", f"        faults: [(vehicle: {vehicle}, motor: 1, kind: {kind}, onset_s: {onset})],\n        network: (")
case("draw_uniform_reversed", fault(onset="Uniform(500.0, 100.0)"))
case("draw_uniform_nan_bound", fault(onset="Uniform(NaN, 500.0)"))
case("draw_uniform_after_end", fault(onset="Uniform(100.0, 5000.0)"))
case("draw_oneof_empty", fault(vehicle="OneOf([])"))
case("draw_oneof_unknown_vehicle", fault(vehicle="OneOf([2, 3, 12])"))
case("draw_force_above_motor_range", fault(kind="HardOver(force_n: Uniform(1.0, 5.0))"))
case("draw_unknown_distribution", fault(onset="Normal(300.0, 50.0)"))
case("draw_vehicle_uniform", fault(vehicle="Uniform(2, 8)"))
case("draw_not_allowed_here", sub(B, "dafd: (threshold_m: 0.2900),", "dafd: (threshold_m: Uniform(0.2, 0.4)),"))
# Network.
case("loss_probability_above_one", sub(B, "loss: Bernoulli(prob: 0.2),", "loss: Bernoulli(prob: 1.2),"))
case("outage_ends_before_start", sub(B, "(start_s: 400.0, end_s: 410.0)", "(start_s: 400.0, end_s: 390.0)"))
# Detection.
case("detection_alpha_one", sub(B, "dafd: (threshold_m: 0.2900),", "dafd: (threshold_m: 0.2900), dnfd: (alpha: 1.0),"))
case("detection_n1_above_n2", sub(B, "dafd: (threshold_m: 0.2900),", "dafd: (threshold_m: 0.2900), dnfd: (n1: 200),"))
case("detection_threshold_negative", sub(B, "dafd: (threshold_m: 0.2900),", "dafd: (threshold_m: -0.3),"))
case("detection_poles_unstable", sub(B, "dafd: (threshold_m: 0.2900),", "dafd: (threshold_m: 0.2900, poles: (-1.0, 0.0)),"))
# User detectors (issue 20): the idcfd binary registers none, so any name is unknown to it; a setting
# that is not finite.
case("detection_custom_unregistered", sub(B, "dafd: (threshold_m: 0.2900),", "dafd: (threshold_m: 0.2900),\n            custom: [(name: \"CHI2\", params: {\"threshold\": 60.0})],"))
case("detection_custom_param_not_finite", sub(B, "dafd: (threshold_m: 0.2900),", "dafd: (threshold_m: 0.2900),\n            custom: [(name: \"CHI2\", params: {\"threshold\": inf})],"))
# References and threats.
case("reference_speed_zero", sub(B, "speed_mps: 0.8,", "speed_mps: 0.0,"))
case("threat_after_end", sub(B, "        network: (", "        threats: [(appears_s: 5000.0, centre_m: (50.0, 50.0), radius_m: 8.0)],\n        network: ("))
case("threat_radius_negative", sub(B, "        network: (", "        threats: [(appears_s: 100.0, centre_m: (50.0, 50.0), radius_m: -8.0)],\n        network: ("))
# Mission (from case_a.ron).
M = mission
case("mission_p_kill_above_one", sub(M, "(edge: (\"m\", \"n2\"), p_kill: 0.3),", "(edge: (\"m\", \"n2\"), p_kill: 1.3),"))
case("mission_p_suppress_negative", sub(M, "p_suppress: 0.5,", "p_suppress: -0.5,"))
case("mission_report_probability_above_one", sub(M, "report_range_m: 100.0,", "report_range_m: 100.0,\n            reports: (unit: (1.2, -0.2)),"))
case("mission_likelihood_row_sum", sub(M, "report_range_m: 100.0,", "report_range_m: 100.0,\n            reports: (decoy: (0.3, 0.8)),"))
case("mission_no_path_to_target", sub(sub(M, "(formation: 1, node: \"T1\")", "(formation: 1, node: \"T9\")"), "(name: \"T3\", at_m: (120.0, -60.0)),", "(name: \"T3\", at_m: (120.0, -60.0)),\n                (name: \"T9\", at_m: (200.0, 200.0)),"))
case("mission_zone_unknown_edge", sub(M, "(edge: (\"s1\", \"T3\"), p_kill: 0.25),", "(edge: (\"s1\", \"T2\"), p_kill: 0.25),"))
case("mission_unknown_node", sub(M, "(\"s2\", \"T3\"),", "(\"s2\", \"T4\"),"))
case("mission_route_cycle", sub(M, "(\"s2\", \"T3\"),", "(\"s2\", \"T3\"), (\"T3\", \"s2\"),"))
case("mission_truth_wrong_count", sub(M, "truth: [Empty, Unit, Decoy, Unit],", "truth: [Unit, Unit, Decoy, Unit],"))
case("mission_hit_unknown_formation", sub(M, "(at_s: 150.0, formation: 3),", "(at_s: 150.0, formation: 4),"))
# What becomes of a detected-faulty vehicle (issue 17): an action that does not exist, and one
# written as a string.
case("mission_on_faulty_unknown_action", sub(M, "losses: Scripted([", "on_faulty: Abandon,\n            losses: Scripted(["))
case("mission_on_faulty_string", sub(M, "losses: Scripted([", "on_faulty: \"keep\",\n            losses: Scripted(["))
# Red that moves (issue 17): the transition over case A's 12 configurations, one row not summing
# to 1, a negative entry, a NaN, a matrix of the wrong size, a relocation probability above one.
def red_matrix(edit, n=12):
    rows = [[1.0 if i == j else 0.0 for j in range(n)] for i in range(n)]
    edit(rows)
    text = ", ".join("[" + ", ".join(repr(x) if x == x else "NaN" for x in r) + "]" for r in rows)
    return sub(M, "losses: Scripted([", "red_moves: Matrix([" + text + "]),\n            losses: Scripted([")
def set_entries(*entries):
    def edit(rows):
        for (i, j, x) in entries:
            rows[i][j] = x
    return edit
case("mission_red_moves_row_sum", red_matrix(set_entries((4, 5, 0.25))))
case("mission_red_moves_negative", red_matrix(set_entries((2, 3, -0.5), (2, 4, 0.5))))
case("mission_red_moves_nan", red_matrix(set_entries((7, 0, float("nan")))))
case("mission_red_moves_wrong_size", red_matrix(lambda rows: None, n=11))
case("mission_red_moves_relocate_above_one", sub(M, "losses: Scripted([", "red_moves: Relocate(1.2),\n            losses: Scripted(["))
# One cause, named once (issue 19): a formation whose graph or reference is invalid is not laid out,
# and the sections that name its vehicles (faults, monitors, links) say nothing more of them.
faulted = sub(sub(B, "        network: (", "        faults: [(vehicle: 8, motor: 1, kind: Float, onset_s: 300.0)],\n        network: ("), "dafd: (threshold_m: 0.2900),", "dafd: (threshold_m: 0.2900), dnfd: (monitors: [8]),")
case("edge_bad_no_follow_on", sub(faulted, "(follower: 9, leader: 8,", "(follower: 9, leader: 12,"))
case("speed_unflyable_no_follow_on", sub(faulted, "speed_mps: 0.8,", "speed_mps: 3.0,"))
# Enum values written the wrong way: the expected form and the variants.
case("kind_struct_variant_positional", fault(kind="LossOfEffectiveness(0.5)"))
case("kind_unit_variant_with_parens", fault(kind="Float()"))
case("loss_struct_variant_positional", sub(B, "loss: Bernoulli(prob: 0.2),", "loss: Bernoulli(0.2),"))
case("kind_field_misnamed", fault(kind="HardOver(force: 3.0)"))
# PHOLD.
case("phold_zero_lps", sub(phold, "lps: 64,", "lps: 0,"))
# Deeply nested.
case("deeply_nested", "(name: \"deep\", seed: 1, duration_s: 1.0, world: " + "[" * 200 + "]" * 200 + ")")

for old in os.listdir(here):
    if old.endswith(".ron"):
        os.remove(os.path.join(here, old))
for name, text in cases.items():
    with open(os.path.join(here, name + ".ron"), "w") as f:
        f.write(text)
print(len(cases), "cases")
