# Design bundle of small triple example (3 kg stages): the design files beside this one were made for the
# suspension and sample rate below. The damping node (at configure) and bring-up
# refuse to run them on a suspension with another fingerprint (a hash of the
# physical parameters and the sample rate; quad_plant_sim.suspension.fingerprint)
# or at a lower rate. Written by quad-design bundle (do not edit).
bundle:
  suspension:
    name: small triple example (3 kg stages)
    file: suspensions/small_triple/suspension.yaml
    osems: suspensions/small_triple/osems.yaml
    stages: [M1, M2, M3]
    modes: 18
  fingerprint: sha256:6346108db5d6028a
  sample_rate_hz: 256.0
  suite_version: 0.1.0
  generated_by: quad-design bundle --suspension suspensions/small_triple/suspension.yaml --rate 256
  generated_utc: '2026-12-18'
  design_inputs:
    damped_below_hz: 10.0
    damped_modes: 16
    noise_limits_at_10hz: {L: 1.0e-16, T: 1.0e-15, V: 1.0e-15, R: 1.0e-14, P: 1.0e-14, Y: 1.0e-14}
    loop_delay_s: 0.0039
    phase_margin_deg: 30.0
    modulus_margin: 0.5
    modal_R:
      L: 0.000198
      V: 0.0147
      Y: 0.000976
      TRP: [0.00176, 0.001, 0.000993]
    multimode_inputs_digest: sha256:47c60901c3d3996c
    modal_config_digest: sha256:d8413e582fde322d
  files: {multimode: multimode_design.yaml, modal: modal_design.yaml, gain_states: gain_states.yaml}
