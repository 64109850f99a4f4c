<?xml version="1.0" encoding="UTF-8"?>
<!--
  Interface contract of the ClutchHydraulics FMU (docs/MODEL.md §2, docs/INTERFACES.md "ClutchHydraulics"):
  one clutch circuit of W2011 §2.4 (direct-acting VFS pressure-reducing valve and clutch piston).
  The system instantiates it once per clutch. Every output is a function of the state only
  (no direct feedthrough: dependencies=""). All parameter defaults are engineering estimates.
  build.rs reads this file and checks that guid equals the hash of the interface.
-->
<fmiModelDescription
  fmiVersion="2.0"
  modelName="ClutchHydraulics"
  guid="{a62f7f46-f732-06b2-8e3c-cbd1a842cd2f}"
  description="Clutch hydraulics of Walker, Zhang, Tamba (2011): VFS pressure-reducing spool valve with seven pressure volumes, spool and clutch piston with plate-pack contact (11 states), integrated by an L-stable error-controlled Rosenbrock-W method with located end-stop and contact events"
  author="dct-fmu"
  version="0.1.0"
  generationTool="dct-fmu"
  variableNamingConvention="flat"
  numberOfEventIndicators="0">

  <CoSimulation
    modelIdentifier="ClutchHydraulics"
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
    <Unit name="A"><BaseUnit A="1"/></Unit>
    <Unit name="m"><BaseUnit m="1"/><DisplayUnit name="mm" factor="1000"/></Unit>
    <Unit name="m2"><BaseUnit m="2"/><DisplayUnit name="mm2" factor="1e6"/></Unit>
    <Unit name="m3"><BaseUnit m="3"/><DisplayUnit name="cm3" factor="1e6"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="m3/s"><BaseUnit m="3" s="-1"/><DisplayUnit name="l/min" factor="60000"/></Unit>
    <Unit name="kg"><BaseUnit kg="1"/></Unit>
    <Unit name="kg/m3"><BaseUnit kg="1" m="-3"/></Unit>
    <Unit name="Pa"><BaseUnit kg="1" m="-1" s="-2"/><DisplayUnit name="bar" factor="1e-5"/></Unit>
    <Unit name="Pa/A"><BaseUnit kg="1" m="-1" s="-2" A="-1"/><DisplayUnit name="bar/A" factor="1e-5"/></Unit>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="N/m"><BaseUnit kg="1" s="-2"/></Unit>
    <Unit name="N.s/m"><BaseUnit kg="1" s="-1"/></Unit>
    <Unit name="N/A"><BaseUnit kg="1" m="1" s="-2" A="-1"/></Unit>
  </UnitDefinitions>

  <TypeDefinitions>
    <SimpleType name="InitialState" description="How the circuit starts (docs/MODEL.md §2)">
      <Enumeration>
        <Item name="steady" value="1" description="Steady state of the inputs at initialization: no start-up transient"/>
        <Item name="empty" value="2" description="At rest with no oil pressure: every pressure 0 (gauge), piston on its stop, spool on its exhaust stop x = -spool_travel"/>
      </Enumeration>
    </SimpleType>
  </TypeDefinitions>

  <LogCategories>
    <Category name="logStatusError" description="Calls that return fmi2Error or fmi2Fatal, with the reason (bad parameters name the parameter)"/>
    <Category name="logStatusWarning" description="Calls that return fmi2Warning, with the reason"/>
    <Category name="logStatusDiscard" description="Calls that return fmi2Discard, with the reason (integrator failure inside a step)"/>
    <Category name="logEvents" description="Located events inside a step: spool end stops, piston end stop, plate contact and separation"/>
    <Category name="logCalls" description="Every FMI call with its arguments"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="0.5" tolerance="1e-6" stepSize="1e-3"/>

  <ModelVariables>
    <!-- Inputs (from index 1) -->
    <ScalarVariable name="solenoid_current" valueReference="1" causality="input" variability="continuous" description="Solenoid current command i, 0..max_current (values above max_current are clamped to it)">
      <Real unit="A" min="0" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="supply_pressure" valueReference="2" causality="input" variability="continuous" description="Line pressure P_L feeding the valve (ideal source, gauge)">
      <Real unit="Pa" displayUnit="bar" min="0" max="1e8" start="2.5e6"/>
    </ScalarVariable>

    <!-- Outputs (from index 3) -->
    <ScalarVariable name="clutch_pressure" valueReference="100" causality="output" variability="continuous" initial="calculated" description="Clutch chamber pressure P_k (gauge)">
      <Real unit="Pa" displayUnit="bar"/>
    </ScalarVariable>
    <ScalarVariable name="control_pressure" valueReference="101" causality="output" variability="continuous" initial="calculated" description="Control gallery pressure P_c (gauge)">
      <Real unit="Pa" displayUnit="bar"/>
    </ScalarVariable>
    <ScalarVariable name="piston_position" valueReference="102" causality="output" variability="continuous" initial="calculated" description="Piston travel x_p from its end stop (plates touch at contact_travel)">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <ScalarVariable name="spool_position" valueReference="103" causality="output" variability="continuous" initial="calculated" description="Spool position x (+ opens supply to control, - opens control to exhaust)">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <ScalarVariable name="clamp_force" valueReference="104" causality="output" variability="continuous" initial="calculated" description="Clamp (normal) force on the plates F_A = F_pack; 0 before contact (W2011: X &lt; X_0)">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="flow_to_clutch" valueReference="105" causality="output" variability="continuous" initial="calculated" description="Flow through the feed orifice d_l into the clutch chamber">
      <Real unit="m3/s" displayUnit="l/min"/>
    </ScalarVariable>
    <ScalarVariable name="supply_gallery_pressure" valueReference="106" causality="output" variability="continuous" initial="calculated" description="Supply gallery pressure P_s (diagnostic)">
      <Real unit="Pa" displayUnit="bar"/>
    </ScalarVariable>
    <ScalarVariable name="exhaust_gallery_pressure" valueReference="107" causality="output" variability="continuous" initial="calculated" description="Exhaust gallery pressure P_e (diagnostic)">
      <Real unit="Pa" displayUnit="bar"/>
    </ScalarVariable>
    <ScalarVariable name="feedback1_pressure" valueReference="108" causality="output" variability="continuous" initial="calculated" description="Pressure P_f1 in feedback chamber 1 (closing end, area A1) (diagnostic)">
      <Real unit="Pa" displayUnit="bar"/>
    </ScalarVariable>
    <ScalarVariable name="feedback2_pressure" valueReference="109" causality="output" variability="continuous" initial="calculated" description="Pressure P_f2 in feedback chamber 2 (opening end, area A2) (diagnostic)">
      <Real unit="Pa" displayUnit="bar"/>
    </ScalarVariable>
    <ScalarVariable name="outlet_pressure" valueReference="110" causality="output" variability="continuous" initial="calculated" description="Outlet line pressure P_o (diagnostic)">
      <Real unit="Pa" displayUnit="bar"/>
    </ScalarVariable>
    <ScalarVariable name="spool_velocity" valueReference="111" causality="output" variability="continuous" initial="calculated" description="Spool velocity (diagnostic)">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="piston_velocity" valueReference="112" causality="output" variability="continuous" initial="calculated" description="Piston velocity (diagnostic)">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="coil_current" valueReference="113" causality="output" variability="continuous" initial="calculated" description="Current acting on the solenoid over the last step: the coil-lag state, or the command of the last step when coil_time_constant = 0 (diagnostic)">
      <Real unit="A"/>
    </ScalarVariable>
    <ScalarVariable name="solenoid_force" valueReference="114" causality="output" variability="continuous" initial="calculated" description="Magnetomotive force F_M = K_i coil_current (diagnostic)">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="supply_flow" valueReference="115" causality="output" variability="continuous" initial="calculated" description="Flow from the line through the inlet orifice, with the line pressure of the last step (diagnostic)">
      <Real unit="m3/s" displayUnit="l/min"/>
    </ScalarVariable>
    <ScalarVariable name="clutch_inflow_volume" valueReference="116" causality="output" variability="continuous" initial="calculated" description="Volume that has entered the clutch chamber since the start, the integral of flow_to_clutch (diagnostic)">
      <Real unit="m3" displayUnit="cm3"/>
    </ScalarVariable>
    <ScalarVariable name="piston_contact" valueReference="117" causality="output" variability="discrete" initial="calculated" description="The piston is on the plate pack (past contact_travel): clamp force can be > 0">
      <Boolean/>
    </ScalarVariable>
    <ScalarVariable name="piston_at_stop" valueReference="118" causality="output" variability="discrete" initial="calculated" description="The piston is held on its end stop x_p = 0 (clutch exhausted)">
      <Boolean/>
    </ScalarVariable>
    <ScalarVariable name="spool_at_stop" valueReference="119" causality="output" variability="discrete" initial="calculated" description="-1: spool held on its exhaust-side stop -x_max; 0: free; +1: held on its supply-side stop +x_max">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="solver_steps" valueReference="120" causality="output" variability="discrete" initial="calculated" description="Accepted internal integrator steps since the start (diagnostic)">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="solver_rejected_steps" valueReference="121" causality="output" variability="discrete" initial="calculated" description="Rejected internal integrator steps since the start (diagnostic)">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="solver_rhs_evaluations" valueReference="122" causality="output" variability="discrete" initial="calculated" description="Right-hand-side evaluations since the start (diagnostic)">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="solver_jacobian_evaluations" valueReference="123" causality="output" variability="discrete" initial="calculated" description="Analytic Jacobian evaluations since the start (diagnostic)">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="solver_events" valueReference="124" causality="output" variability="discrete" initial="calculated" description="Located events (end stops, contact) since the start (diagnostic)">
      <Integer/>
    </ScalarVariable>

    <!-- Parameters (from index 28) -->
    <ScalarVariable name="fluid_density" valueReference="200" causality="parameter" variability="fixed" initial="exact" description="Fluid density rho (estimate, docs/MODEL.md §2.4)">
      <Real unit="kg/m3" min="500" max="1500" start="850"/>
    </ScalarVariable>
    <ScalarVariable name="bulk_modulus" valueReference="201" causality="parameter" variability="fixed" initial="exact" description="Effective bulk modulus beta of the fluid (no entrained air) (estimate, docs/MODEL.md §2.4)">
      <Real unit="Pa" displayUnit="bar" min="1e7" max="1e10" start="1.5e9"/>
    </ScalarVariable>
    <ScalarVariable name="discharge_coefficient" valueReference="202" causality="parameter" variability="fixed" initial="exact" description="Discharge coefficient C_d of every orifice and metering edge (estimate, docs/MODEL.md §2.4)">
      <Real unit="1" min="0.01" max="1" start="0.65"/>
    </ScalarVariable>
    <ScalarVariable name="laminar_transition_pressure" valueReference="203" causality="parameter" variability="fixed" initial="exact" description="Pressure drop p_tr below which the orifice law blends C1 into a laminar (linear-like) law (estimate, docs/MODEL.md §2.4)">
      <Real unit="Pa" displayUnit="bar" min="1" max="1e6" start="1e4"/>
    </ScalarVariable>
    <ScalarVariable name="vapour_pressure" valueReference="204" causality="parameter" variability="fixed" initial="exact" description="Vapour limit (gauge): pressures are clamped at it instead of falling to negative absolute pressure">
      <Real unit="Pa" displayUnit="bar" min="-1e6" max="0" start="-1e5"/>
    </ScalarVariable>
    <ScalarVariable name="spool_diameter" valueReference="205" causality="parameter" variability="fixed" initial="exact" description="Spool diameter D_s; the closing-end feedback area is A1 = pi D_s^2/4 (estimate, docs/MODEL.md §2.4)">
      <Real unit="m" displayUnit="mm" min="1e-3" max="0.05" start="7e-3"/>
    </ScalarVariable>
    <ScalarVariable name="spool_mass" valueReference="206" causality="parameter" variability="fixed" initial="exact" description="Spool (and armature) mass m_s (estimate, docs/MODEL.md §2.4)">
      <Real unit="kg" min="1e-4" max="1" start="0.02"/>
    </ScalarVariable>
    <ScalarVariable name="spool_damping" valueReference="207" causality="parameter" variability="fixed" initial="exact" description="Viscous spool damping c_s (estimate, docs/MODEL.md §2.4)">
      <Real unit="N.s/m" min="0" max="1e4" start="5"/>
    </ScalarVariable>
    <ScalarVariable name="spool_spring_stiffness" valueReference="208" causality="parameter" variability="fixed" initial="exact" description="Spool spring stiffness k_v (estimate, docs/MODEL.md §2.4)">
      <Real unit="N/m" min="0" max="1e7" start="3000"/>
    </ScalarVariable>
    <ScalarVariable name="spool_spring_preload" valueReference="209" causality="parameter" variability="fixed" initial="exact" description="Spool spring preload F_v0 (closing) (estimate, docs/MODEL.md §2.4)">
      <Real unit="N" min="0" max="1000" start="2"/>
    </ScalarVariable>
    <ScalarVariable name="spool_travel" valueReference="210" causality="parameter" variability="fixed" initial="exact" description="Spool end-stop travel x_max either side of null (estimate, docs/MODEL.md §2.4)">
      <Real unit="m" displayUnit="mm" min="1e-6" max="0.01" start="0.4e-3"/>
    </ScalarVariable>
    <ScalarVariable name="radial_clearance" valueReference="211" causality="parameter" variability="fixed" initial="exact" description="Radial clearance c_r between spool and bore: leakage of a closed edge (W2011 Eqs. 18-19) (estimate, docs/MODEL.md §2.4)">
      <Real unit="m" displayUnit="mm" min="1e-8" max="1e-4" start="5e-6"/>
    </ScalarVariable>
    <ScalarVariable name="feedback_area_difference" valueReference="212" causality="parameter" variability="fixed" initial="exact" description="Feedback area difference A1 - A2 (8 mm2): sets the static gain (K_i i - F_v0)/(A1 - A2) (estimate, docs/MODEL.md §2.4)">
      <Real unit="m2" displayUnit="mm2" min="1e-9" max="1e-3" start="8e-6"/>
    </ScalarVariable>
    <ScalarVariable name="solenoid_force_gain" valueReference="213" causality="parameter" variability="fixed" initial="exact" description="Solenoid force gain K_i, F_M = K_i i (estimate, docs/MODEL.md §2.4)">
      <Real unit="N/A" min="0.01" max="1e4" start="18"/>
    </ScalarVariable>
    <ScalarVariable name="max_current" valueReference="214" causality="parameter" variability="fixed" initial="exact" description="Largest solenoid current i_max (estimate, docs/MODEL.md §2.4)">
      <Real unit="A" min="0.01" max="100" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="coil_time_constant" valueReference="215" causality="parameter" variability="fixed" initial="exact" description="Coil lag tau_i, tau_i di/dt = i_cmd - i (adds a 12th state); 0 = no lag (estimate, docs/MODEL.md §2.4)">
      <Real unit="s" min="0" max="1" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="inlet_orifice_diameter" valueReference="216" causality="parameter" variability="fixed" initial="exact" description="Inlet orifice d_in, line to supply gallery (estimate, docs/MODEL.md §2.4)">
      <Real unit="m" displayUnit="mm" min="1e-5" max="0.05" start="3e-3"/>
    </ScalarVariable>
    <ScalarVariable name="exhaust_orifice_diameter" valueReference="217" causality="parameter" variability="fixed" initial="exact" description="Exhaust orifice d_ex, exhaust gallery to tank (estimate, docs/MODEL.md §2.4)">
      <Real unit="m" displayUnit="mm" min="1e-5" max="0.05" start="3e-3"/>
    </ScalarVariable>
    <ScalarVariable name="damping_orifice_diameter" valueReference="218" causality="parameter" variability="fixed" initial="exact" description="Damping orifice d_f between the control gallery and each feedback chamber (estimate, docs/MODEL.md §2.4)">
      <Real unit="m" displayUnit="mm" min="1e-5" max="0.05" start="0.6e-3"/>
    </ScalarVariable>
    <ScalarVariable name="outlet_orifice_diameter" valueReference="219" causality="parameter" variability="fixed" initial="exact" description="Outlet orifice d_o, control gallery to outlet line (estimate, docs/MODEL.md §2.4)">
      <Real unit="m" displayUnit="mm" min="1e-5" max="0.05" start="4e-3"/>
    </ScalarVariable>
    <ScalarVariable name="feed_orifice_diameter" valueReference="220" causality="parameter" variability="fixed" initial="exact" description="Feed orifice d_l, outlet line to clutch chamber (estimate, docs/MODEL.md §2.4)">
      <Real unit="m" displayUnit="mm" min="1e-5" max="0.05" start="4e-3"/>
    </ScalarVariable>
    <ScalarVariable name="supply_gallery_volume" valueReference="221" causality="parameter" variability="fixed" initial="exact" description="Supply gallery volume V_s (estimate, docs/MODEL.md §2.4)">
      <Real unit="m3" displayUnit="cm3" min="1e-9" max="1e-3" start="0.5e-6"/>
    </ScalarVariable>
    <ScalarVariable name="control_gallery_volume" valueReference="222" causality="parameter" variability="fixed" initial="exact" description="Control gallery volume V_c (estimate, docs/MODEL.md §2.4)">
      <Real unit="m3" displayUnit="cm3" min="1e-9" max="1e-3" start="1e-6"/>
    </ScalarVariable>
    <ScalarVariable name="exhaust_gallery_volume" valueReference="223" causality="parameter" variability="fixed" initial="exact" description="Exhaust gallery volume V_e (estimate, docs/MODEL.md §2.4)">
      <Real unit="m3" displayUnit="cm3" min="1e-9" max="1e-3" start="0.5e-6"/>
    </ScalarVariable>
    <ScalarVariable name="feedback_chamber_volume" valueReference="224" causality="parameter" variability="fixed" initial="exact" description="Volume V_f of each feedback chamber at x = 0 (V_f - A1 x and V_f + A2 x); must exceed A1 spool_travel (estimate, docs/MODEL.md §2.4)">
      <Real unit="m3" displayUnit="cm3" min="1e-9" max="1e-3" start="0.2e-6"/>
    </ScalarVariable>
    <ScalarVariable name="outlet_line_volume" valueReference="225" causality="parameter" variability="fixed" initial="exact" description="Outlet line volume V_o (estimate, docs/MODEL.md §2.4)">
      <Real unit="m3" displayUnit="cm3" min="1e-9" max="1e-3" start="2e-6"/>
    </ScalarVariable>
    <ScalarVariable name="clutch_dead_volume" valueReference="226" causality="parameter" variability="fixed" initial="exact" description="Clutch chamber volume V_k0 at x_p = 0 (chamber volume V_k0 + A_p x_p) (estimate, docs/MODEL.md §2.4)">
      <Real unit="m3" displayUnit="cm3" min="1e-9" max="1e-2" start="15e-6"/>
    </ScalarVariable>
    <ScalarVariable name="piston_area" valueReference="227" causality="parameter" variability="fixed" initial="exact" description="Clutch piston area A_p (estimate, docs/MODEL.md §2.4)">
      <Real unit="m2" displayUnit="mm2" min="1e-5" max="1" start="6.5e-3"/>
    </ScalarVariable>
    <ScalarVariable name="piston_mass" valueReference="228" causality="parameter" variability="fixed" initial="exact" description="Piston mass m_p (estimate, docs/MODEL.md §2.4)">
      <Real unit="kg" min="1e-3" max="100" start="0.5"/>
    </ScalarVariable>
    <ScalarVariable name="piston_damping" valueReference="229" causality="parameter" variability="fixed" initial="exact" description="Viscous piston damping c_p (estimate, docs/MODEL.md §2.4)">
      <Real unit="N.s/m" min="0" max="1e6" start="500"/>
    </ScalarVariable>
    <ScalarVariable name="return_spring_preload" valueReference="230" causality="parameter" variability="fixed" initial="exact" description="Return spring preload F_s0 (estimate, docs/MODEL.md §2.4)">
      <Real unit="N" min="0" max="1e5" start="600"/>
    </ScalarVariable>
    <ScalarVariable name="return_spring_stiffness" valueReference="231" causality="parameter" variability="fixed" initial="exact" description="Return spring stiffness k_s (estimate, docs/MODEL.md §2.4)">
      <Real unit="N/m" min="0" max="1e9" start="1.5e5"/>
    </ScalarVariable>
    <ScalarVariable name="contact_travel" valueReference="232" causality="parameter" variability="fixed" initial="exact" description="Piston travel X_0 at which the plates touch (W2011 §2.2 contact model) (estimate, docs/MODEL.md §2.4)">
      <Real unit="m" displayUnit="mm" min="1e-6" max="0.05" start="1.5e-3"/>
    </ScalarVariable>
    <ScalarVariable name="plate_pack_stiffness" valueReference="233" causality="parameter" variability="fixed" initial="exact" description="Plate-pack stiffness k_pack once in contact (estimate, docs/MODEL.md §2.4)">
      <Real unit="N/m" min="0" max="1e11" start="2e7"/>
    </ScalarVariable>
    <ScalarVariable name="plate_pack_damping" valueReference="234" causality="parameter" variability="fixed" initial="exact" description="Plate-pack damping c_pack once in contact (estimate, docs/MODEL.md §2.4)">
      <Real unit="N.s/m" min="0" max="1e7" start="2e3"/>
    </ScalarVariable>
    <ScalarVariable name="initial_state" valueReference="235" causality="parameter" variability="fixed" initial="exact" description="steady: start at the steady state of the inputs given at initialization (locked clutch pressurised, open one exhausted, no start-up transient); empty: at rest with no oil pressure: every pressure 0 (gauge), piston on its stop, spool on its exhaust stop x = -spool_travel (the spring preload holds it there: spool_spring_preload/spool_spring_stiffness exceeds spool_travel, so x = 0 is not a rest position)">
      <Enumeration declaredType="InitialState" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="solver_tolerance" valueReference="236" causality="parameter" variability="fixed" initial="exact" description="Relative tolerance of the internal stiff integrator; 0 = the tolerance of fmi2SetupExperiment, else the DefaultExperiment tolerance">
      <Real unit="1" min="0" max="0.1" start="0"/>
    </ScalarVariable>

    <!-- Calculated parameters (from index 65) -->
    <ScalarVariable name="closing_feedback_area" valueReference="300" causality="calculatedParameter" variability="fixed" initial="calculated" description="A1 = pi spool_diameter^2/4, feedback area at the closing end">
      <Real unit="m2" displayUnit="mm2"/>
    </ScalarVariable>
    <ScalarVariable name="opening_feedback_area" valueReference="301" causality="calculatedParameter" variability="fixed" initial="calculated" description="A2 = A1 - feedback_area_difference, feedback area at the opening end">
      <Real unit="m2" displayUnit="mm2"/>
    </ScalarVariable>
    <ScalarVariable name="kiss_point_pressure" valueReference="302" causality="calculatedParameter" variability="fixed" initial="calculated" description="Kiss-point pressure (F_s0 + k_s X_0)/A_p: the steady clutch pressure at which the plates start to carry load">
      <Real unit="Pa" displayUnit="bar"/>
    </ScalarVariable>
    <ScalarVariable name="kiss_point_current" valueReference="303" causality="calculatedParameter" variability="fixed" initial="calculated" description="Current whose near-null valve balance (K_i i - F_v0)/(A1 - A2) gives the kiss-point pressure">
      <Real unit="A"/>
    </ScalarVariable>
    <ScalarVariable name="pressure_per_current" valueReference="304" causality="calculatedParameter" variability="fixed" initial="calculated" description="Static valve gain K_i/(A1 - A2)">
      <Real unit="Pa/A" displayUnit="bar/A"/>
    </ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <!-- Every output is a function of the state: no direct feedthrough. -->
      <Unknown index="3" dependencies=""/>
      <Unknown index="4" dependencies=""/>
      <Unknown index="5" dependencies=""/>
      <Unknown index="6" dependencies=""/>
      <Unknown index="7" dependencies=""/>
      <Unknown index="8" dependencies=""/>
      <Unknown index="9" dependencies=""/>
      <Unknown index="10" dependencies=""/>
      <Unknown index="11" dependencies=""/>
      <Unknown index="12" dependencies=""/>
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
    </Outputs>
    <InitialUnknowns>
      <Unknown index="3"/>
      <Unknown index="4"/>
      <Unknown index="5"/>
      <Unknown index="6"/>
      <Unknown index="7"/>
      <Unknown index="8"/>
      <Unknown index="9"/>
      <Unknown index="10"/>
      <Unknown index="11"/>
      <Unknown index="12"/>
      <Unknown index="13"/>
      <Unknown index="14"/>
      <Unknown index="15"/>
      <Unknown index="16"/>
      <Unknown index="17"/>
      <Unknown index="18"/>
      <Unknown index="19"/>
      <Unknown index="20"/>
      <Unknown index="21"/>
      <Unknown index="22"/>
      <Unknown index="23"/>
      <Unknown index="24"/>
      <Unknown index="25"/>
      <Unknown index="26"/>
      <Unknown index="27"/>
      <Unknown index="65"/>
      <Unknown index="66"/>
      <Unknown index="67"/>
      <Unknown index="68"/>
      <Unknown index="69"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
