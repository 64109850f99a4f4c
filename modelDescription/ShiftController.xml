<?xml version="1.0" encoding="UTF-8"?>
<!--
  Interface contract of the ShiftController FMU (docs/MODEL.md §3, docs/INTERFACES.md "ShiftController").
  A discrete-time controller: every output changes only at the samples t0 + k sample_period
  inside fmi2DoStep and is held between them, so no output depends directly on an input
  (dependencies="" throughout). build.rs generates the Rust constants from this file and checks
  that guid is the hash of the interface.
-->
<fmiModelDescription
  fmiVersion="2.0"
  modelName="ShiftController"
  guid="{6c7b7ee6-b6cd-2baa-9316-cd6b26177f6e}"
  description="Clutch-to-clutch shift controller of Walker, Zhang, Tamba (2011) Fig. 8 for 3rd and 4th gear: the 3-4 power-on upshift (preparation, torque phase, inertia phase with engine speed control, optionally torque balancing, lock-up) and the 4-3 power-on (kickdown) and coast downshifts; hydraulic (solenoid currents) or ideal (clamp forces) actuation"
  author="dct-fmu"
  version="0.1.0"
  generationTool="dct-fmu"
  variableNamingConvention="flat"
  numberOfEventIndicators="0">

  <CoSimulation
    modelIdentifier="ShiftController"
    needsExecutionTool="false"
    canHandleVariableCommunicationStepSize="true"
    canInterpolateInputs="false"
    maxOutputDerivativeOrder="0"
    canRunAsynchronuously="false"
    canBeInstantiatedOnlyOncePerProcess="false"
    canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"
    providesDirectionalDerivative="false"/>

  <UnitDefinitions>
    <Unit name="1"/>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="m"><BaseUnit m="1"/><DisplayUnit name="mm" factor="1000"/></Unit>
    <Unit name="m2"><BaseUnit m="2"/></Unit>
    <Unit name="kg.m2"><BaseUnit kg="1" m="2"/></Unit>
    <Unit name="rad/s"><BaseUnit s="-1" rad="1"/><DisplayUnit name="rpm" factor="9.549296585513721"/></Unit>
    <Unit name="rad/s2"><BaseUnit s="-2" rad="1"/></Unit>
    <Unit name="A"><BaseUnit A="1"/></Unit>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="N/A"><BaseUnit kg="1" m="1" s="-2" A="-1"/></Unit>
    <Unit name="N/m"><BaseUnit kg="1" s="-2"/></Unit>
    <Unit name="N.m"><BaseUnit kg="1" m="2" s="-2"/></Unit>
    <Unit name="N.m/s"><BaseUnit kg="1" m="2" s="-3"/></Unit>
    <Unit name="N.m/rad"><BaseUnit kg="1" m="2" s="-2" rad="-1"/></Unit>
    <Unit name="N.m.s/rad"><BaseUnit kg="1" m="2" s="-1" rad="-1"/></Unit>
    <Unit name="N.m/Pa"><BaseUnit m="3"/></Unit>
    <Unit name="Pa"><BaseUnit kg="1" m="-1" s="-2"/><DisplayUnit name="bar" factor="1e-5"/></Unit>
  </UnitDefinitions>

  <TypeDefinitions>
    <SimpleType name="Strategy" description="Engine control during the inertia phase (docs/MODEL.md §3)">
      <Enumeration>
        <Item name="speed" value="1" description="Throttle reduced so that the engine speed follows the synchronous speed of the new gear (PI with feed-forward; W2011 Fig. 11)"/>
        <Item name="speed_torque" value="2" description="As speed, and near synchronisation the engine torque is set to match the clutch torque (torque balancing, W2011 Fig. 12)"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="Actuation" description="What the controller drives">
      <Enumeration>
        <Item name="hydraulic" value="1" description="Solenoid currents into ClutchHydraulics through the torque-pressure-current map"/>
        <Item name="ideal" value="2" description="Clamp forces straight into the Powertrain (W2011 §3.1)"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="TorquePhaseMode" description="Shape of the torque handover">
      <Enumeration>
        <Item name="ramp" value="1" description="The on-coming torque ramps up in torque_phase_time, no faster than the off-going clutch hands its torque over; the off-going capacity ramps to 0 (W2011 Fig. 10)"/>
        <Item name="step" value="2" description="Both step at the torque-phase start (W2011 Figs. 11-13 with hydraulics)"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="TargetTorqueMode" description="Where the on-coming target torque comes from">
      <Enumeration>
        <Item name="estimate" value="1" description="torque_estimate_gain x T_req, T_req from the off-going clutch's torque estimate, low-pass filtered while steady and taken at the shift command"/>
        <Item name="fixed" value="2" description="fixed_target_torque (W2011 Fig. 10: 300 N.m)"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="ShiftType" description="What the shift in progress does (docs/MODEL.md §3, Downshifts)">
      <Enumeration>
        <Item name="no_shift" value="0" description="Steady in current_gear"/>
        <Item name="upshift" value="1" description="3-4 power-on upshift: torque phase, then inertia phase (W2011 §3)"/>
        <Item name="power_on_downshift" value="2" description="4-3 with the engine driving (kickdown): inertia phase first (the off-going clutch slips, the engine rises to 3rd's speed), then the torque phase at synchronism"/>
        <Item name="coast_downshift" value="3" description="4-3 with the engine dragged (pedal released): torque phase first, then the on-coming clutch pulls the engine up to 3rd's speed"/>
      </Enumeration>
    </SimpleType>
  </TypeDefinitions>

  <LogCategories>
    <Category name="logStatusError" description="Calls that return fmi2Error or fmi2Fatal, with the reason"/>
    <Category name="logStatusWarning" description="Calls that return fmi2Warning, and warnings about inputs and refused shift requests"/>
    <Category name="logStatusDiscard" description="Calls that return fmi2Discard, with the reason"/>
    <Category name="logEvents" description="Shift phase changes with their sample time"/>
    <Category name="logCalls" description="Every FMI call with its arguments"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="3" tolerance="1e-7" stepSize="1e-3"/>

  <ModelVariables>
    <!-- Inputs (index 1-12) -->
    <ScalarVariable name="accelerator_pedal" valueReference="1" causality="input" variability="continuous" description="Driver demand (accelerator pedal, 0..1); the throttle follows it outside the inertia phase">
      <Real unit="1" min="0" max="1" start="0.3"/>
    </ScalarVariable>
    <ScalarVariable name="requested_gear" valueReference="2" causality="input" variability="discrete" description="Requested gear (3 or 4); a change requests the shift to it: at once while steady, queued (queued_gear) during a shift. The value at initialization requests nothing; 0 or other values are ignored (warning)">
      <Integer start="3"/>
    </ScalarVariable>
    <ScalarVariable name="engine_speed" valueReference="3" causality="input" variability="continuous" description="Engine speed omega_E">
      <Real unit="rad/s" displayUnit="rpm" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="drum_speed" valueReference="4" causality="input" variability="continuous" description="Clutch drum speed omega_D">
      <Real unit="rad/s" displayUnit="rpm" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="transmission_speed" valueReference="5" causality="input" variability="continuous" description="Transmission speed omega_T, referred to the wheel">
      <Real unit="rad/s" displayUnit="rpm" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="clutch1_pressure" valueReference="6" causality="input" variability="continuous" description="Clutch 1 chamber pressure P_k1 from the hydraulics (hydraulic actuation; part of the controller contract, for controllers that close a pressure loop: this controller commands the pressure open loop and only checks the value)">
      <Real unit="Pa" displayUnit="bar" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="clutch2_pressure" valueReference="7" causality="input" variability="continuous" description="Clutch 2 chamber pressure P_k2 from the hydraulics (as clutch1_pressure)">
      <Real unit="Pa" displayUnit="bar" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="clutch1_torque_estimate" valueReference="8" causality="input" variability="continuous" description="Average-torque estimate of clutch 1 (W2011 Eqs. 11-13): while clutch 1 is engaged it is low-pass filtered (torque_estimate_filter_time) and taken at the shift command; during a shift it tracks the handover">
      <Real unit="N.m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="clutch2_torque_estimate" valueReference="9" causality="input" variability="continuous" description="Average-torque estimate of clutch 2 (W2011 Eqs. 11-13)">
      <Real unit="N.m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="engine_torque" valueReference="10" causality="input" variability="continuous" description="Engine torque T_E (fallback for the off-going torque when the estimate is missing)">
      <Real unit="N.m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="clutch1_locked" valueReference="11" causality="input" variability="discrete" description="Clutch 1 is stuck">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="clutch2_locked" valueReference="12" causality="input" variability="discrete" description="Clutch 2 is stuck (the on-coming clutch of the 3-4 upshift: locking ends the inertia phase)">
      <Boolean start="false"/>
    </ScalarVariable>
    <!-- Outputs (index 13-37) -->
    <ScalarVariable name="clutch1_solenoid_current" valueReference="100" causality="output" variability="continuous" initial="calculated" description="Solenoid current command of clutch 1 (hydraulic actuation; also set in ideal actuation)">
      <Real unit="A"/>
    </ScalarVariable>
    <ScalarVariable name="clutch2_solenoid_current" valueReference="101" causality="output" variability="continuous" initial="calculated" description="Solenoid current command of clutch 2 (hydraulic actuation; also set in ideal actuation)">
      <Real unit="A"/>
    </ScalarVariable>
    <ScalarVariable name="clutch1_force_command" valueReference="102" causality="output" variability="continuous" initial="calculated" description="Clamp-force command of clutch 1 for ideal actuation (also set in hydraulic actuation: the steady force of the commanded pressure)">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="clutch2_force_command" valueReference="103" causality="output" variability="continuous" initial="calculated" description="Clamp-force command of clutch 2 for ideal actuation (also set in hydraulic actuation: the steady force of the commanded pressure)">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="throttle" valueReference="104" causality="output" variability="continuous" initial="calculated" description="Engine throttle command (0..1)">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="shift_phase" valueReference="105" causality="output" variability="discrete" initial="calculated" description="0 steady, 1 preparation, 2 torque phase, 3 inertia phase, 4 lock-up">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="current_gear" valueReference="106" causality="output" variability="discrete" initial="calculated" description="Gear the controller holds engaged (the new gear from lock-up on)">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="target_clutch_torque" valueReference="107" causality="output" variability="continuous" initial="calculated" description="Target torque of the on-coming clutch for the inertia phase (gain x T_req or the fixed value); 0 while no shift has started">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="clutch1_pressure_command" valueReference="108" causality="output" variability="continuous" initial="calculated" description="Clutch 1 pressure the controller commands (through the torque-pressure-current map)">
      <Real unit="Pa" displayUnit="bar"/>
    </ScalarVariable>
    <ScalarVariable name="clutch2_pressure_command" valueReference="109" causality="output" variability="continuous" initial="calculated" description="Clutch 2 pressure the controller commands">
      <Real unit="Pa" displayUnit="bar"/>
    </ScalarVariable>
    <ScalarVariable name="clutch1_torque_command" valueReference="110" causality="output" variability="continuous" initial="calculated" description="Torque clutch 1 is commanded to carry (static capacity while locked, kinetic torque while slipping); the lock-up value is the full capacity">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="clutch2_torque_command" valueReference="111" causality="output" variability="continuous" initial="calculated" description="Torque clutch 2 is commanded to carry">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="required_torque" valueReference="112" causality="output" variability="continuous" initial="calculated" description="T_req = (gamma_off/gamma_on) T_avg,off + the extra inertia-deceleration torque, fixed at the shift start">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="sampled_offgoing_torque" valueReference="113" causality="output" variability="continuous" initial="calculated" description="T_avg,off: the off-going clutch's torque estimate at the shift start, low-pass filtered (torque_estimate_filter_time) while steady">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="oncoming_slip_speed" valueReference="114" causality="output" variability="continuous" initial="calculated" description="Slip of the on-coming clutch omega_D - gamma_on omega_T at the last sample (0 while no shift)">
      <Real unit="rad/s" displayUnit="rpm"/>
    </ScalarVariable>
    <ScalarVariable name="engine_speed_reference" valueReference="115" causality="output" variability="continuous" initial="calculated" description="Engine speed reference of the inertia-phase speed control (the engine speed outside it)">
      <Real unit="rad/s" displayUnit="rpm"/>
    </ScalarVariable>
    <ScalarVariable name="engine_torque_demand" valueReference="116" causality="output" variability="continuous" initial="calculated" description="Engine torque the throttle is set for in the inertia phase (map inversion); the map torque of the pedal otherwise">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="shift_command_time" valueReference="117" causality="output" variability="continuous" initial="calculated" description="Time of the last shift command (start of the preparation); -1 before the first shift">
      <Real unit="s"/>
    </ScalarVariable>
    <ScalarVariable name="torque_phase_start_time" valueReference="118" causality="output" variability="continuous" initial="calculated" description="Start of the torque phase of the last shift; -1 before">
      <Real unit="s"/>
    </ScalarVariable>
    <ScalarVariable name="inertia_phase_start_time" valueReference="119" causality="output" variability="continuous" initial="calculated" description="Start of the inertia phase of the last shift; -1 before">
      <Real unit="s"/>
    </ScalarVariable>
    <ScalarVariable name="lockup_start_time" valueReference="120" causality="output" variability="continuous" initial="calculated" description="Lock-up instant of the last shift (start of phase 4); -1 before">
      <Real unit="s"/>
    </ScalarVariable>
    <ScalarVariable name="shift_duration" valueReference="121" causality="output" variability="continuous" initial="calculated" description="Shift command to lock-up of the last shift; -1 before the first lock-up">
      <Real unit="s"/>
    </ScalarVariable>
    <ScalarVariable name="torque_balancing_active" valueReference="122" causality="output" variability="discrete" initial="calculated" description="The speed_torque strategy is balancing engine torque against the clutch torque (slip inside the balancing window)">
      <Boolean/>
    </ScalarVariable>
    <ScalarVariable name="shift_count" valueReference="123" causality="output" variability="discrete" initial="calculated" description="Completed shifts (lock-ups) since the start">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="warning_count" valueReference="124" causality="output" variability="discrete" initial="calculated" description="Warnings logged since the start (bad inputs, refused requests, timeouts)">
      <Integer/>
    </ScalarVariable>
    <!-- Parameters (index 38-92) -->
    <ScalarVariable name="shift_start_time" valueReference="200" causality="parameter" variability="fixed" initial="exact" description="Time of the time-triggered shift to the other gear (3-4 from 3rd, 4-3 from 4th); a negative value disables it">
      <Real unit="s" min="-10000000000.0" max="10000000000.0" start="2.0"/>
    </ScalarVariable>
    <ScalarVariable name="strategy" valueReference="201" causality="parameter" variability="fixed" initial="exact" description="Engine control in the inertia phase: speed (engine speed follows the synchronous speed) or speed_torque (plus torque balancing before lock-up, W2011 Fig. 12)">
      <Enumeration declaredType="Strategy" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="actuation" valueReference="202" causality="parameter" variability="fixed" initial="exact" description="hydraulic: solenoid currents through the torque-pressure-current map; ideal: clamp forces straight to the powertrain">
      <Enumeration declaredType="Actuation" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="torque_estimate_gain" valueReference="203" causality="parameter" variability="fixed" initial="exact" description="Gain on T_req for the on-coming target torque (1.0 nominal, 1.1 for W2011 Fig. 13)">
      <Real unit="1" min="0" max="10" start="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="sample_period" valueReference="204" causality="parameter" variability="fixed" initial="exact" description="Controller sample period; samples at t0 + k sample_period, zero-order hold between them">
      <Real unit="s" min="1e-06" max="1" start="0.001"/>
    </ScalarVariable>
    <ScalarVariable name="initial_gear" valueReference="205" causality="parameter" variability="fixed" initial="exact" description="Gear engaged at the start: 3 (clutch 1) or 4 (clutch 2); must match the powertrain's">
      <Integer min="3" max="4" start="3"/>
    </ScalarVariable>
    <ScalarVariable name="preparation_time" valueReference="206" causality="parameter" variability="fixed" initial="exact" description="Shift preparation (phase 1) duration (W2011 Fig. 11: about 100 ms)">
      <Real unit="s" min="0" max="10" start="0.1"/>
    </ScalarVariable>
    <ScalarVariable name="fast_fill_time" valueReference="207" causality="parameter" variability="fixed" initial="exact" description="Fast-fill pulse of the on-coming clutch at the start of the preparation; with kiss_point_margin it brings the plates to the kiss point about 70 ms after the command, before the torque phase (estimate)">
      <Real unit="s" min="0" max="10" start="0.038"/>
    </ScalarVariable>
    <ScalarVariable name="fast_fill_current" valueReference="208" causality="parameter" variability="fixed" initial="exact" description="Solenoid current of the fast-fill pulse (estimate)">
      <Real unit="A" min="0" max="100" start="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="kiss_point_margin" valueReference="209" causality="parameter" variability="fixed" initial="exact" description="After the fast fill the on-coming clutch is held this far above the kiss-point pressure: enough to finish the stroke whatever the hydraulic tolerances, a drag of about 20-30 N.m (estimate)">
      <Real unit="Pa" displayUnit="bar" min="-1000000.0" max="10000000.0" start="40000.0"/>
    </ScalarVariable>
    <ScalarVariable name="offgoing_pressure_margin" valueReference="210" causality="parameter" variability="fixed" initial="exact" description="In preparation the engaged clutch drops to the pressure whose static capacity equals its estimated torque, plus this margin (estimate)">
      <Real unit="Pa" displayUnit="bar" min="0" max="10000000.0" start="200000.0"/>
    </ScalarVariable>
    <ScalarVariable name="torque_phase_time" valueReference="211" causality="parameter" variability="fixed" initial="exact" description="Torque phase (phase 2): the duration of the handover ramps (ramp mode), or the time between the step and the inertia phase (step mode); in ramp mode it ends earlier when the off-going clutch's torque estimate falls to offgoing_release_torque">
      <Real unit="s" min="0" max="10" start="0.05"/>
    </ScalarVariable>
    <ScalarVariable name="torque_phase_mode" valueReference="212" causality="parameter" variability="fixed" initial="exact" description="ramp: the on-coming torque ramps towards handover_torque_ratio x torque_estimate_gain x T_avg,off in torque_phase_time, no faster than the off-going clutch's remaining torque over handover_tracking_time, while the off-going capacity ramps to 0; step: both step at the torque-phase start (W2011 with hydraulics)">
      <Enumeration declaredType="TorquePhaseMode" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="target_torque_mode" valueReference="213" causality="parameter" variability="fixed" initial="exact" description="estimate: target = torque_estimate_gain x T_req; fixed: target = fixed_target_torque (W2011 Fig. 10)">
      <Enumeration declaredType="TargetTorqueMode" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="fixed_target_torque" valueReference="214" causality="parameter" variability="fixed" initial="exact" description="Target on-coming torque in target_torque_mode=fixed (W2011 Fig. 10: 300 N.m)">
      <Real unit="N.m" min="0" max="10000.0" start="300"/>
    </ScalarVariable>
    <ScalarVariable name="deceleration_torque_time" valueReference="215" causality="parameter" variability="fixed" initial="exact" description="Intended inertia-phase time for the extra on-coming torque that decelerates engine and drum to the new synchronous speed: T_extra = (engine_inertia + drum_inertia) slip_0 / deceleration_torque_time, added to T_req; 0 = no extra torque, the engine speed control decelerates the engine (default: any extra torque is a step in the output torque at the end of the handover)">
      <Real unit="s" min="0" max="100" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="inertia_phase_time" valueReference="216" causality="parameter" variability="fixed" initial="exact" description="Intended inertia-phase time of the engine speed reference: the slip reference ramps from its value at the inertia-phase start to 0 in this time (estimate)">
      <Real unit="s" min="0.001" max="100" start="0.3"/>
    </ScalarVariable>
    <ScalarVariable name="max_inertia_phase_time" valueReference="217" causality="parameter" variability="fixed" initial="exact" description="Safety: lock-up is forced (warning) when the inertia phase lasts longer">
      <Real unit="s" min="0.001" max="100" start="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="speed_controller_gain" valueReference="218" causality="parameter" variability="fixed" initial="exact" description="Proportional gain of the engine speed controller (engine torque per rad/s of speed error)">
      <Real unit="N.m.s/rad" min="0" max="100000.0" start="10"/>
    </ScalarVariable>
    <ScalarVariable name="speed_controller_integral_gain" valueReference="219" causality="parameter" variability="fixed" initial="exact" description="Integral gain of the engine speed controller (engine torque per rad of integrated speed error)">
      <Real unit="N.m/rad" min="0" max="10000000.0" start="200"/>
    </ScalarVariable>
    <ScalarVariable name="sync_speed_filter_time" valueReference="220" causality="parameter" variability="fixed" initial="exact" description="Time constant of the first-order filter on the synchronous speed gamma_on omega_T used in the speed reference (0 = none)">
      <Real unit="s" min="0" max="10" start="0.05"/>
    </ScalarVariable>
    <ScalarVariable name="acceleration_window" valueReference="249" causality="parameter" variability="fixed" initial="exact" description="Window of the least-squares estimate of the transmission acceleration (feed-forward of the drum acceleration gamma_on alpha_T in the engine torque demand); it averages out the 38 Hz ripple (about 6 periods)">
      <Real unit="s" min="0" max="10" start="0.15"/>
    </ScalarVariable>
    <ScalarVariable name="oncoming_damping_gain" valueReference="250" causality="parameter" variability="fixed" initial="exact" description="Inertia phase: the on-coming torque is lowered by this gain times gamma_on (omega_T - its least-squares line over acceleration_window), which damps the 38 Hz transmission-vehicle mode excited by the handover (ideal actuation only, ignored with hydraulic: through the valve lag it destabilises the mode); 0 = docs/MODEL.md's constant target torque (an extension, not in W2011; 2 is a good value for ideal actuation)">
      <Real unit="N.m.s/rad" min="0" max="10000.0" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="balancing_slip_threshold" valueReference="221" causality="parameter" variability="fixed" initial="exact" description="speed_torque: torque balancing starts when the on-coming slip falls below this; the slip-reference rate then falls along a smoothstep from the ramp rate to balancing_min_slip_rate at zero slip, which brings the engine torque up to the clutch torque before lock-up">
      <Real unit="rad/s" displayUnit="rpm" min="0" max="10000.0" start="20"/>
    </ScalarVariable>
    <ScalarVariable name="balancing_min_slip_rate" valueReference="222" causality="parameter" variability="fixed" initial="exact" description="speed_torque: the slowest slip-reference rate of the balancing (at zero slip), so that the clutch does lock; about gamma_on alpha_T, the rate at which the vehicle alone closes the slip when the engine torque equals the clutch torque">
      <Real unit="rad/s2" min="0.001" max="1000000.0" start="20"/>
    </ScalarVariable>
    <ScalarVariable name="lockup_slip_threshold" valueReference="223" causality="parameter" variability="fixed" initial="exact" description="Lock-up when the on-coming clutch reports locked, its |slip| falls below this, or the slip changes sign">
      <Real unit="rad/s" displayUnit="rpm" min="0" max="1000.0" start="0.5"/>
    </ScalarVariable>
    <ScalarVariable name="lockup_time" valueReference="224" causality="parameter" variability="fixed" initial="exact" description="Duration of the lock-up phase (phase 4) before the controller returns to steady (phase 0) in the new gear">
      <Real unit="s" min="0" max="10" start="0.1"/>
    </ScalarVariable>
    <ScalarVariable name="torque_restoration_rate" valueReference="256" causality="parameter" variability="fixed" initial="exact" description="After lock-up the engine torque returns from its value at lock-up to the driver's demand (the pedal's map torque) at no more than this rate, as a throttle-driven engine does (air-path lag) and a drivability calibration would; 0 = at once, an ideal torque actuator (estimate)">
      <Real unit="N.m/s" min="0" max="1000000000.0" start="2500"/>
    </ScalarVariable>
    <ScalarVariable name="engine_inertia" valueReference="226" causality="parameter" variability="fixed" initial="exact" description="Engine inertia I_E for the feed-forward and the extra torque (W2011 Table 1)">
      <Real unit="kg.m2" min="0.0001" max="100" start="0.6"/>
    </ScalarVariable>
    <ScalarVariable name="drum_inertia" valueReference="227" causality="parameter" variability="fixed" initial="exact" description="Clutch drum inertia I_D (W2011 Table 1)">
      <Real unit="kg.m2" min="0.0001" max="100" start="0.2"/>
    </ScalarVariable>
    <ScalarVariable name="clutch1_gear_ratio" valueReference="228" causality="parameter" variability="fixed" initial="exact" description="gamma_1 of 3rd gear incl. final drive (W2011 §4)">
      <Real unit="1" min="0.1" max="50" start="4.443"/>
    </ScalarVariable>
    <ScalarVariable name="clutch2_gear_ratio" valueReference="229" causality="parameter" variability="fixed" initial="exact" description="gamma_2 of 4th gear incl. final drive (W2011 §4)">
      <Real unit="1" min="0.1" max="50" start="3.3912"/>
    </ScalarVariable>
    <ScalarVariable name="friction_surfaces" valueReference="230" causality="parameter" variability="fixed" initial="exact" description="Number of friction surfaces n (Powertrain default)">
      <Integer min="1" max="40" start="8"/>
    </ScalarVariable>
    <ScalarVariable name="kinetic_friction_coefficient" valueReference="231" causality="parameter" variability="fixed" initial="exact" description="mu_D, for the torque of a slipping clutch (Powertrain default)">
      <Real unit="1" min="0.001" max="1" start="0.12"/>
    </ScalarVariable>
    <ScalarVariable name="static_friction_coefficient" valueReference="232" causality="parameter" variability="fixed" initial="exact" description="mu_S, for the capacity of a locked clutch (Powertrain default)">
      <Real unit="1" min="0.001" max="1" start="0.14"/>
    </ScalarVariable>
    <ScalarVariable name="clutch_outer_radius" valueReference="233" causality="parameter" variability="fixed" initial="exact" description="r_o of the friction lining (Powertrain default)">
      <Real unit="m" displayUnit="mm" min="0.01" max="1" start="0.1"/>
    </ScalarVariable>
    <ScalarVariable name="clutch_inner_radius" valueReference="234" causality="parameter" variability="fixed" initial="exact" description="r_i of the friction lining (Powertrain default)">
      <Real unit="m" displayUnit="mm" min="0" max="1" start="0.075"/>
    </ScalarVariable>
    <ScalarVariable name="piston_area" valueReference="235" causality="parameter" variability="fixed" initial="exact" description="Piston area A_p (ClutchHydraulics default)">
      <Real unit="m2" min="1e-06" max="1" start="0.0065"/>
    </ScalarVariable>
    <ScalarVariable name="return_spring_preload" valueReference="236" causality="parameter" variability="fixed" initial="exact" description="Return-spring preload F_s0 (ClutchHydraulics default)">
      <Real unit="N" min="0" max="1000000.0" start="600"/>
    </ScalarVariable>
    <ScalarVariable name="return_spring_stiffness" valueReference="237" causality="parameter" variability="fixed" initial="exact" description="Return-spring stiffness k_s (ClutchHydraulics default)">
      <Real unit="N/m" min="0" max="1000000000.0" start="150000.0"/>
    </ScalarVariable>
    <ScalarVariable name="contact_travel" valueReference="238" causality="parameter" variability="fixed" initial="exact" description="Piston travel X_0 to the plates (ClutchHydraulics default)">
      <Real unit="m" displayUnit="mm" min="0" max="0.1" start="0.0015"/>
    </ScalarVariable>
    <ScalarVariable name="solenoid_force_gain" valueReference="239" causality="parameter" variability="fixed" initial="exact" description="Solenoid force gain K_i (ClutchHydraulics default)">
      <Real unit="N/A" min="1e-06" max="10000.0" start="18"/>
    </ScalarVariable>
    <ScalarVariable name="spool_spring_preload" valueReference="240" causality="parameter" variability="fixed" initial="exact" description="Spool spring preload F_v0 (ClutchHydraulics default)">
      <Real unit="N" min="0" max="10000.0" start="2"/>
    </ScalarVariable>
    <ScalarVariable name="feedback_area_difference" valueReference="241" causality="parameter" variability="fixed" initial="exact" description="A1 - A2 of the valve feedback (ClutchHydraulics default)">
      <Real unit="m2" min="1e-09" max="0.01" start="8e-06"/>
    </ScalarVariable>
    <ScalarVariable name="spool_spring_stiffness" valueReference="242" causality="parameter" variability="fixed" initial="exact" description="Spool spring stiffness k_v (ClutchHydraulics default)">
      <Real unit="N/m" min="0" max="100000000.0" start="3000"/>
    </ScalarVariable>
    <ScalarVariable name="radial_clearance" valueReference="243" causality="parameter" variability="fixed" initial="exact" description="Radial clearance c_r of the spool edges (ClutchHydraulics default): with the leakage balance it gives the steady spool position x in P_c = (K_i i - F_v0 - k_v x)/(A1 - A2)">
      <Real unit="m" displayUnit="mm" min="0" max="0.001" start="5e-06"/>
    </ScalarVariable>
    <ScalarVariable name="supply_pressure" valueReference="246" causality="parameter" variability="fixed" initial="exact" description="Line pressure P_L assumed in the steady spool position (ClutchHydraulics start value)">
      <Real unit="Pa" displayUnit="bar" min="1000.0" max="100000000.0" start="2500000.0"/>
    </ScalarVariable>
    <ScalarVariable name="plate_pack_stiffness" valueReference="247" causality="parameter" variability="fixed" initial="exact" description="Plate-pack stiffness k_pack (ClutchHydraulics default): on the pack F_A = (P A_p - F_s0 - k_s X_0)/(1 + k_s/k_pack)">
      <Real unit="N/m" min="1" max="1000000000000.0" start="20000000.0"/>
    </ScalarVariable>
    <ScalarVariable name="max_current" valueReference="244" causality="parameter" variability="fixed" initial="exact" description="Largest solenoid current i_max: the full (lock-up) command (ClutchHydraulics default)">
      <Real unit="A" min="1e-06" max="100" start="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="ideal_lock_capacity" valueReference="245" causality="parameter" variability="fixed" initial="exact" description="Ideal actuation: static capacity a locked clutch gets (W2011 §3.1: 1000 N.m)">
      <Real unit="N.m" min="0" max="100000.0" start="1000"/>
    </ScalarVariable>
    <ScalarVariable name="handover_torque_ratio" valueReference="251" causality="parameter" variability="fixed" initial="exact" description="Torque phase: the on-coming clutch ramps to this ratio times torque_estimate_gain times T_avg,off (the off-going clutch's torque at the command; above 1 a small overlap that keeps the torque hole down), capped at the target; the rest of the way to the target comes in the inertia phase over target_ramp_time (estimate)">
      <Real unit="1" min="0" max="10" start="1.3"/>
    </ScalarVariable>
    <ScalarVariable name="target_ramp_time" valueReference="252" causality="parameter" variability="fixed" initial="exact" description="Inertia phase: the on-coming torque rises from its handover value to the target along a smooth ramp of this duration (about two periods of the 38 Hz transmission-vehicle mode, which the rise would otherwise excite; estimate)">
      <Real unit="s" min="0" max="10" start="0.05"/>
    </ScalarVariable>
    <ScalarVariable name="offgoing_release_torque" valueReference="253" causality="parameter" variability="fixed" initial="exact" description="Torque phase: the off-going clutch is released (and the inertia phase begins) when its torque estimate falls to this value or passes its minimum, i.e. when the on-coming clutch carries the input torque (estimate)">
      <Real unit="N.m" min="0" max="10000.0" start="5"/>
    </ScalarVariable>
    <ScalarVariable name="handover_tracking_time" valueReference="254" causality="parameter" variability="fixed" initial="exact" description="Torque phase: the on-coming torque rises no faster than the off-going clutch's remaining torque divided by this time, so that the off-going torque decays smoothly to zero (0 = the plain ramp; estimate)">
      <Real unit="s" min="0" max="10" start="0.01"/>
    </ScalarVariable>
    <ScalarVariable name="torque_estimate_filter_time" valueReference="257" causality="parameter" variability="fixed" initial="exact" description="Time constant of the first-order low-pass of the engaged clutch's torque estimate while steady; its value at the shift command is T_avg,off, so that the driveline's ringing (the almost undamped 5.6 Hz mode in 3rd) does not set the shift's torques (0 = the estimate at the command; estimate)">
      <Real unit="s" min="0" max="100" start="0.2"/>
    </ScalarVariable>
    <!-- Calculated parameters (index 93-97) -->
    <ScalarVariable name="clutch_effective_radius" valueReference="300" causality="calculatedParameter" variability="fixed" initial="calculated" description="R_eff = (2/3)(r_o^3 - r_i^3)/(r_o^2 - r_i^2)">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <ScalarVariable name="kiss_point_pressure" valueReference="301" causality="calculatedParameter" variability="fixed" initial="calculated" description="(F_s0 + k_s X_0)/A_p: the pressure at which the plates start to carry load">
      <Real unit="Pa" displayUnit="bar"/>
    </ScalarVariable>
    <ScalarVariable name="kiss_point_current" valueReference="302" causality="calculatedParameter" variability="fixed" initial="calculated" description="Current of the kiss-point pressure through the steady valve balance">
      <Real unit="A"/>
    </ScalarVariable>
    <ScalarVariable name="ideal_lock_force" valueReference="303" causality="calculatedParameter" variability="fixed" initial="calculated" description="Ideal actuation: clamp force of a locked clutch, ideal_lock_capacity/(n mu_S R_eff)">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="torque_per_pressure" valueReference="304" causality="calculatedParameter" variability="fixed" initial="calculated" description="Kinetic torque gain n mu_D R_eff A_p above the kiss point">
      <Real unit="N.m/Pa"/>
    </ScalarVariable>
    <!-- Shift type, target and queue; the downshift calibration (index 98-103) -->
    <ScalarVariable name="shift_type" valueReference="125" causality="output" variability="discrete" initial="calculated" description="What the shift in progress does (no_shift while steady)">
      <Enumeration declaredType="ShiftType"/>
    </ScalarVariable>
    <ScalarVariable name="target_gear" valueReference="126" causality="output" variability="discrete" initial="calculated" description="Gear the shift in progress goes to (current_gear while steady)">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="queued_gear" valueReference="127" causality="output" variability="discrete" initial="calculated" description="A requested_gear that changed during a shift, to be shifted to when the shift has ended; 0 for none">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="downshift_inertia_phase_time" valueReference="258" causality="parameter" variability="fixed" initial="exact" description="Downshifts: time in which the engine speed reference rises to 3rd's synchronous speed (raised cosine; est.)">
      <Real unit="s" min="1e-3" max="10" start="0.4"/>
    </ScalarVariable>
    <ScalarVariable name="downshift_torque_phase_time" valueReference="260" causality="parameter" variability="fixed" initial="exact" description="Power-on downshift: time in which the on-coming torque rises to the engine torque at synchronism (raised cosine; slower than an upshift's: the output torque rises from the inertia phase's sag to 3rd's; est.)">
      <Real unit="s" min="0" max="10" start="0.15"/>
    </ScalarVariable>
    <ScalarVariable name="downshift_blip_fraction" valueReference="259" causality="parameter" variability="fixed" initial="exact" description="Coast downshift: share of the torque that speeds the engine up given by a throttle blip (0: the on-coming clutch does it all)">
      <Real unit="1" min="0" max="1" start="0"/>
    </ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <Unknown index="13" dependencies=""/>
      <Unknown index="14" dependencies=""/>
      <Unknown index="15" dependencies=""/>
      <Unknown index="16" dependencies=""/>
      <Unknown index="17" dependencies=""/>
      <Unknown index="18" dependencies=""/>
      <Unknown index="19" dependencies=""/>
      <Unknown index="20" dependencies=""/>
      <Unknown index="21" dependencies=""/>
      <Unknown index="22" dependencies=""/>
      <Unknown index="23" dependencies=""/>
      <Unknown index="24" dependencies=""/>
      <Unknown index="25" dependencies=""/>
      <Unknown index="26" dependencies=""/>
      <Unknown index="27" dependencies=""/>
      <Unknown index="28" dependencies=""/>
      <Unknown index="29" dependencies=""/>
      <Unknown index="30" dependencies=""/>
      <Unknown index="31" dependencies=""/>
      <Unknown index="32" dependencies=""/>
      <Unknown index="33" dependencies=""/>
      <Unknown index="34" dependencies=""/>
      <Unknown index="35" dependencies=""/>
      <Unknown index="36" dependencies=""/>
      <Unknown index="37" dependencies=""/>
      <Unknown index="98" dependencies=""/>
      <Unknown index="99" dependencies=""/>
      <Unknown index="100" dependencies=""/>
    </Outputs>
    <!-- In initialization mode the outputs depend on the parameters and on no connected input
         but the pedal and the engine speed (throttle, engine_speed_reference,
         engine_torque_demand): the controller cuts the system's algebraic loop, so that an
         importer (OMSimulator) can initialize the system without iterating over it. -->
    <InitialUnknowns>
      <Unknown index="13" dependencies="38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92"/>
      <Unknown index="14" dependencies="38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92"/>
      <Unknown index="15" dependencies="38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92"/>
      <Unknown index="16" dependencies="38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92"/>
      <Unknown index="17" dependencies="1 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92"/>
      <Unknown index="18" dependencies="38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92"/>
      <Unknown index="19" dependencies="38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92"/>
      <Unknown index="20" dependencies="38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92"/>
      <Unknown index="21" dependencies="38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92"/>
      <Unknown index="22" dependencies="38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92"/>
      <Unknown index="23" dependencies="38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92"/>
      <Unknown index="24" dependencies="38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92"/>
      <Unknown index="25" dependencies="38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92"/>
      <Unknown index="26" dependencies="38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92"/>
      <Unknown index="27" dependencies="38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92"/>
      <Unknown index="28" dependencies="3 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92"/>
      <Unknown index="29" dependencies="1 3 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92"/>
      <Unknown index="30" dependencies="38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92"/>
      <Unknown index="31" dependencies="38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92"/>
      <Unknown index="32" dependencies="38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92"/>
      <Unknown index="33" dependencies="38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92"/>
      <Unknown index="34" dependencies="38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92"/>
      <Unknown index="35" dependencies="38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92"/>
      <Unknown index="36" dependencies="38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92"/>
      <Unknown index="37" dependencies="38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92"/>
      <Unknown index="93" dependencies="38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92"/>
      <Unknown index="94" dependencies="38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92"/>
      <Unknown index="95" dependencies="38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92"/>
      <Unknown index="96" dependencies="38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92"/>
      <Unknown index="97" dependencies="38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92"/>
      <Unknown index="98" dependencies=""/>
      <Unknown index="99" dependencies="43"/>
      <Unknown index="100" dependencies=""/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
