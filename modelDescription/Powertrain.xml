<?xml version="1.0" encoding="UTF-8"?>
<!--
  Interface contract of the Powertrain FMU (docs/MODEL.md §1, docs/INTERFACES.md "Powertrain").
  build.rs reads this file: value references, types, causality, variability, start values and
  min/max of the Rust code are generated from it, and the guid must equal the hash of the
  interface (build.rs prints the expected value when it does not).
-->
<fmiModelDescription
  fmiVersion="2.0"
  modelName="Powertrain"
  guid="{2c2802bd-8cd0-3633-c888-0c68ae76202f}"
  description="DCT powertrain of Walker, Zhang, Tamba (2011): 4-DOF/3-DOF hybrid model with stick-slip wet clutches, engine torque map and vehicle road load"
  author="dct-fmu"
  version="0.1.0"
  generationTool="dct-fmu"
  variableNamingConvention="flat"
  numberOfEventIndicators="0">

  <CoSimulation
    modelIdentifier="Powertrain"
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
    <Unit name="kg"><BaseUnit kg="1"/></Unit>
    <Unit name="kg/m3"><BaseUnit kg="1" m="-3"/></Unit>
    <Unit name="kg.m2"><BaseUnit kg="1" m="2"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/><DisplayUnit name="deg" factor="57.29577951308232"/></Unit>
    <Unit name="rad/s"><BaseUnit s="-1" rad="1"/><DisplayUnit name="rpm" factor="9.549296585513721"/></Unit>
    <Unit name="rad/s2"><BaseUnit s="-2" rad="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/><DisplayUnit name="km/h" factor="3.6"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="N.m"><BaseUnit kg="1" m="2" s="-2"/></Unit>
    <Unit name="N.m/rad"><BaseUnit kg="1" m="2" s="-2" rad="-1"/></Unit>
    <Unit name="N.m.s/rad"><BaseUnit kg="1" m="2" s="-1" rad="-1"/></Unit>
    <Unit name="J"><BaseUnit kg="1" m="2" s="-2"/></Unit>
  </UnitDefinitions>

  <TypeDefinitions>
    <SimpleType name="ParameterPreset" description="Which values the transmission inertia and drive-shaft stiffness take (docs/MODEL.md §1.8)">
      <Enumeration>
        <Item name="table1" value="1" description="W2011 Table 1 as printed (I_T = 0.28 kg.m2, K_T = 16000 N.m/rad)"/>
        <Item name="table2-fit" value="2" description="dct-fmu's least-squares fit to W2011 Table 2's closed-clutch modes (I_T = 2.47 kg.m2, K_T = 1.17e5 N.m/rad); our fit, not the paper's data"/>
        <Item name="custom" value="3" description="transmission_inertia and driveshaft_stiffness as given"/>
      </Enumeration>
    </SimpleType>
  </TypeDefinitions>

  <LogCategories>
    <Category name="logStatusError" description="Calls that return fmi2Error or fmi2Fatal, with the reason"/>
    <Category name="logStatusWarning" description="Calls that return fmi2Warning, with the reason"/>
    <Category name="logStatusDiscard" description="Calls that return fmi2Discard, with the reason"/>
    <Category name="logEvents" description="Clutch lock and break-away events located inside a step"/>
    <Category name="logCalls" description="Every FMI call with its arguments"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="3" tolerance="1e-7" stepSize="1e-4"/>

  <ModelVariables>
    <!-- Inputs (index 1-4) -->
    <ScalarVariable name="throttle" valueReference="1" causality="input" variability="continuous" description="Engine throttle (0 closed, 1 wide open)">
      <Real unit="1" min="0" max="1" start="0.3"/>
    </ScalarVariable>
    <ScalarVariable name="clutch1_clamp_force" valueReference="2" causality="input" variability="continuous" description="Clamp (normal) force on clutch 1 (3rd gear); the start value gives 1000 N.m static capacity">
      <Real unit="N" min="0" max="1e6" start="10135"/>
    </ScalarVariable>
    <ScalarVariable name="clutch2_clamp_force" valueReference="3" causality="input" variability="continuous" description="Clamp (normal) force on clutch 2 (4th gear)">
      <Real unit="N" min="0" max="1e6" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="road_grade" valueReference="4" causality="input" variability="continuous" description="Road grade angle phi, positive uphill (W2011 Eq. 14)">
      <Real unit="rad" displayUnit="deg" min="-0.5" max="0.5" start="0"/>
    </ScalarVariable>

    <!-- Outputs (index 5-35) -->
    <ScalarVariable name="engine_speed" valueReference="100" causality="output" variability="continuous" initial="calculated" description="Engine (flywheel) speed omega_E">
      <Real unit="rad/s" displayUnit="rpm"/>
    </ScalarVariable>
    <ScalarVariable name="drum_speed" valueReference="101" causality="output" variability="continuous" initial="calculated" description="Clutch drum speed omega_D">
      <Real unit="rad/s" displayUnit="rpm"/>
    </ScalarVariable>
    <ScalarVariable name="transmission_speed" valueReference="102" causality="output" variability="continuous" initial="calculated" description="Transmission speed omega_T, referred to the wheel">
      <Real unit="rad/s" displayUnit="rpm"/>
    </ScalarVariable>
    <ScalarVariable name="wheel_speed" valueReference="103" causality="output" variability="continuous" initial="calculated" description="Wheel (vehicle) speed omega_V">
      <Real unit="rad/s" displayUnit="rpm"/>
    </ScalarVariable>
    <ScalarVariable name="vehicle_speed" valueReference="104" causality="output" variability="continuous" initial="calculated" description="Vehicle speed v = omega_V R_W">
      <Real unit="m/s" displayUnit="km/h"/>
    </ScalarVariable>
    <ScalarVariable name="vehicle_acceleration" valueReference="105" causality="output" variability="continuous" initial="calculated" description="Vehicle (linear) acceleration dv/dt">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="wheel_acceleration" valueReference="106" causality="output" variability="continuous" initial="calculated" description="Wheel angular acceleration d(omega_V)/dt">
      <Real unit="rad/s2"/>
    </ScalarVariable>
    <ScalarVariable name="clutch1_slip_speed" valueReference="107" causality="output" variability="continuous" initial="calculated" description="Slip of clutch 1, omega_D - gamma_1 omega_T">
      <Real unit="rad/s" displayUnit="rpm"/>
    </ScalarVariable>
    <ScalarVariable name="clutch2_slip_speed" valueReference="108" causality="output" variability="continuous" initial="calculated" description="Slip of clutch 2, omega_D - gamma_2 omega_T">
      <Real unit="rad/s" displayUnit="rpm"/>
    </ScalarVariable>
    <ScalarVariable name="clutch1_torque" valueReference="109" causality="output" variability="continuous" initial="calculated" description="Torque transmitted by clutch 1 (kinetic friction when slipping, constraint torque when locked)">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="clutch2_torque" valueReference="110" causality="output" variability="continuous" initial="calculated" description="Torque transmitted by clutch 2 (kinetic friction when slipping, constraint torque when locked)">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="clutch1_torque_estimate" valueReference="111" causality="output" variability="continuous" initial="calculated" description="Average-torque estimate of clutch 1, W2011 Eqs. 11-13">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="clutch2_torque_estimate" valueReference="112" causality="output" variability="continuous" initial="calculated" description="Average-torque estimate of clutch 2, W2011 Eqs. 11-13">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="engine_torque" valueReference="113" causality="output" variability="continuous" initial="calculated" description="Engine torque T_E from the map (after the optional lag)">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="output_shaft_torque" valueReference="114" causality="output" variability="continuous" initial="calculated" description="Drive-shaft torque K_T (theta_T - theta_V) + C_T (omega_T - omega_V)">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="clutch1_friction_energy" valueReference="115" causality="output" variability="continuous" initial="calculated" description="Energy dissipated in clutch 1 since the start, integral of |T_C1 slip| dt">
      <Real unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="clutch2_friction_energy" valueReference="116" causality="output" variability="continuous" initial="calculated" description="Energy dissipated in clutch 2 since the start, integral of |T_C2 slip| dt">
      <Real unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="engine_work" valueReference="117" causality="output" variability="continuous" initial="calculated" description="Work done by the engine torque since the start, integral of T_E omega_E dt (diagnostic)">
      <Real unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="road_load_work" valueReference="118" causality="output" variability="continuous" initial="calculated" description="Work done against the road load since the start, integral of T_V omega_V dt (diagnostic)">
      <Real unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="damper_energy" valueReference="119" causality="output" variability="continuous" initial="calculated" description="Energy dissipated in the dampers C_D and C_T since the start (diagnostic)">
      <Real unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="kinetic_energy" valueReference="120" causality="output" variability="continuous" initial="calculated" description="Kinetic energy of the four inertias (diagnostic)">
      <Real unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="spring_energy" valueReference="121" causality="output" variability="continuous" initial="calculated" description="Potential energy of the two shaft springs K_D and K_T (diagnostic)">
      <Real unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="road_load_torque" valueReference="122" causality="output" variability="continuous" initial="calculated" description="Vehicle resistance torque at the wheel T_V, W2011 Eqs. 14-15">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="clutch1_capacity" valueReference="123" causality="output" variability="continuous" initial="calculated" description="Static torque capacity of clutch 1, n mu_S R_eff F_A1">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="clutch2_capacity" valueReference="124" causality="output" variability="continuous" initial="calculated" description="Static torque capacity of clutch 2, n mu_S R_eff F_A2">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="clutch1_locked" valueReference="125" causality="output" variability="discrete" initial="calculated" description="Clutch 1 is stuck (3rd gear engaged)">
      <Boolean/>
    </ScalarVariable>
    <ScalarVariable name="clutch2_locked" valueReference="126" causality="output" variability="discrete" initial="calculated" description="Clutch 2 is stuck (4th gear engaged)">
      <Boolean/>
    </ScalarVariable>
    <ScalarVariable name="engaged_gear" valueReference="127" causality="output" variability="discrete" initial="calculated" description="3 or 4 while the clutch of that gear is locked, 0 while both slip">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="clutch_events" valueReference="128" causality="output" variability="discrete" initial="calculated" description="Number of lock and break-away events since the start (diagnostic)">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="solver_steps" valueReference="129" causality="output" variability="discrete" initial="calculated" description="Accepted internal integrator steps since the start (diagnostic)">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="solver_rhs_evaluations" valueReference="130" causality="output" variability="discrete" initial="calculated" description="Right-hand-side evaluations since the start (diagnostic)">
      <Integer/>
    </ScalarVariable>

    <!-- Parameters (index 36-63) -->
    <ScalarVariable name="parameter_preset" valueReference="200" causality="parameter" variability="fixed" initial="exact" description="table1: W2011 Table 1; table2-fit: our fit to W2011 Table 2 (sets transmission inertia and drive-shaft stiffness); custom: transmission_inertia and driveshaft_stiffness as given">
      <Enumeration declaredType="ParameterPreset" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="engine_inertia" valueReference="201" causality="parameter" variability="fixed" initial="exact" description="Engine and flywheel inertia I_E (W2011 Table 1)">
      <Real unit="kg.m2" min="1e-4" max="100" start="0.6"/>
    </ScalarVariable>
    <ScalarVariable name="drum_inertia" valueReference="202" causality="parameter" variability="fixed" initial="exact" description="Clutch drum inertia I_D (W2011 Table 1)">
      <Real unit="kg.m2" min="1e-4" max="100" start="0.2"/>
    </ScalarVariable>
    <ScalarVariable name="transmission_inertia" valueReference="203" causality="parameter" variability="fixed" initial="exact" description="Transmission inertia I_T referred to the wheel (W2011 Table 1); used only with parameter_preset=custom">
      <Real unit="kg.m2" min="1e-4" max="1000" start="0.28"/>
    </ScalarVariable>
    <ScalarVariable name="vehicle_inertia" valueReference="204" causality="parameter" variability="fixed" initial="exact" description="Vehicle inertia I_V at the wheel (W2011 Table 1)">
      <Real unit="kg.m2" min="1e-2" max="1e5" start="68.82"/>
    </ScalarVariable>
    <ScalarVariable name="damper_stiffness" valueReference="205" causality="parameter" variability="fixed" initial="exact" description="Stiffness K_D between engine and clutch drum (W2011 Table 1)">
      <Real unit="N.m/rad" min="1" max="1e8" start="77000"/>
    </ScalarVariable>
    <ScalarVariable name="driveshaft_stiffness" valueReference="206" causality="parameter" variability="fixed" initial="exact" description="Stiffness K_T between transmission and vehicle (W2011 Table 1); used only with parameter_preset=custom">
      <Real unit="N.m/rad" min="1" max="1e8" start="16000"/>
    </ScalarVariable>
    <ScalarVariable name="damper_damping" valueReference="207" causality="parameter" variability="fixed" initial="exact" description="Damping C_D between engine and clutch drum (W2011 Table 1)">
      <Real unit="N.m.s/rad" min="0" max="1e5" start="1.76"/>
    </ScalarVariable>
    <ScalarVariable name="driveshaft_damping" valueReference="208" causality="parameter" variability="fixed" initial="exact" description="Damping C_T between transmission and vehicle (W2011 Table 1)">
      <Real unit="N.m.s/rad" min="0" max="1e5" start="0.12"/>
    </ScalarVariable>
    <ScalarVariable name="clutch1_gear_ratio" valueReference="209" causality="parameter" variability="fixed" initial="exact" description="Ratio gamma_1 of 3rd gear including the final drive (W2011 §4)">
      <Real unit="1" min="0.1" max="50" start="4.443"/>
    </ScalarVariable>
    <ScalarVariable name="clutch2_gear_ratio" valueReference="210" causality="parameter" variability="fixed" initial="exact" description="Ratio gamma_2 of 4th gear including the final drive (W2011 §4)">
      <Real unit="1" min="0.1" max="50" start="3.3912"/>
    </ScalarVariable>
    <ScalarVariable name="wheel_radius" valueReference="211" causality="parameter" variability="fixed" initial="exact" description="Rolling radius R_W (W2011 §4)">
      <Real unit="m" displayUnit="mm" min="0.05" max="2" start="0.32"/>
    </ScalarVariable>
    <ScalarVariable name="friction_surfaces" valueReference="212" causality="parameter" variability="fixed" initial="exact" description="Number of friction surfaces n per clutch (estimate)">
      <Integer min="1" max="40" start="8"/>
    </ScalarVariable>
    <ScalarVariable name="clutch_outer_radius" valueReference="213" causality="parameter" variability="fixed" initial="exact" description="Outer radius r_o of the friction lining (estimate; W2011 calls it a diameter)">
      <Real unit="m" displayUnit="mm" min="0.01" max="1" start="0.1"/>
    </ScalarVariable>
    <ScalarVariable name="clutch_inner_radius" valueReference="214" causality="parameter" variability="fixed" initial="exact" description="Inner radius r_i of the friction lining (estimate), below the outer radius">
      <Real unit="m" displayUnit="mm" min="0" max="1" start="0.075"/>
    </ScalarVariable>
    <ScalarVariable name="kinetic_friction_coefficient" valueReference="215" causality="parameter" variability="fixed" initial="exact" description="Kinetic friction coefficient mu_D (estimate, wet paper on steel)">
      <Real unit="1" min="0.001" max="1" start="0.12"/>
    </ScalarVariable>
    <ScalarVariable name="static_friction_coefficient" valueReference="216" causality="parameter" variability="fixed" initial="exact" description="Static friction coefficient mu_S (estimate), not below mu_D">
      <Real unit="1" min="0.001" max="1" start="0.14"/>
    </ScalarVariable>
    <ScalarVariable name="vehicle_mass" valueReference="217" causality="parameter" variability="fixed" initial="exact" description="Vehicle mass M_v (derived: I_V / R_W^2)">
      <Real unit="kg" min="1" max="1e5" start="672"/>
    </ScalarVariable>
    <ScalarVariable name="frontal_area" valueReference="218" causality="parameter" variability="fixed" initial="exact" description="Frontal area A_v (estimate)">
      <Real unit="m2" min="0" max="100" start="2.2"/>
    </ScalarVariable>
    <ScalarVariable name="drag_coefficient" valueReference="219" causality="parameter" variability="fixed" initial="exact" description="Aerodynamic drag coefficient C_x (estimate; W2011's C_D)">
      <Real unit="1" min="0" max="5" start="0.3"/>
    </ScalarVariable>
    <ScalarVariable name="rolling_resistance_coefficient" valueReference="220" causality="parameter" variability="fixed" initial="exact" description="Rolling resistance coefficient C_r (estimate; W2011's C_T)">
      <Real unit="1" min="0" max="1" start="0.015"/>
    </ScalarVariable>
    <ScalarVariable name="air_density" valueReference="221" causality="parameter" variability="fixed" initial="exact" description="Air density rho_air (estimate)">
      <Real unit="kg/m3" min="0" max="10" start="1.2"/>
    </ScalarVariable>
    <ScalarVariable name="gravity" valueReference="222" causality="parameter" variability="fixed" initial="exact" description="Gravitational acceleration g">
      <Real unit="m/s2" min="0" max="100" start="9.81"/>
    </ScalarVariable>
    <ScalarVariable name="lock_speed_tolerance" valueReference="223" causality="parameter" variability="fixed" initial="exact" description="omega_lock (W2011's 0*): a slip below it counts as synchronous for locking at once">
      <Real unit="rad/s" min="1e-9" max="10" start="1e-3"/>
    </ScalarVariable>
    <ScalarVariable name="engine_torque_lag" valueReference="224" causality="parameter" variability="fixed" initial="exact" description="Time constant tau_E of a first-order engine torque lag; 0 = the paper's static map">
      <Real unit="s" min="0" max="10" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="initial_vehicle_speed" valueReference="225" causality="parameter" variability="fixed" initial="exact" description="Vehicle speed at the start time (steady start in the initial gear)">
      <Real unit="m/s" displayUnit="km/h" min="0.1" max="100" start="22.22222222222222"/>
    </ScalarVariable>
    <ScalarVariable name="initial_gear" valueReference="226" causality="parameter" variability="fixed" initial="exact" description="Gear engaged at the start: 3 (clutch 1 locked) or 4 (clutch 2 locked)">
      <Integer min="3" max="4" start="3"/>
    </ScalarVariable>
    <ScalarVariable name="engine_map_file" valueReference="227" causality="parameter" variability="fixed" initial="exact" description="Engine torque map CSV (path or file: URI); empty = the map shipped in resources/engine_map.csv">
      <String start=""/>
    </ScalarVariable>

    <!-- Calculated parameters (index 64-66) -->
    <ScalarVariable name="clutch_effective_radius" valueReference="300" causality="calculatedParameter" variability="fixed" initial="calculated" description="Effective friction radius R_eff = (2/3)(r_o^3 - r_i^3)/(r_o^2 - r_i^2) (W2011 Eq. 10)">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <ScalarVariable name="effective_transmission_inertia" valueReference="301" causality="calculatedParameter" variability="fixed" initial="calculated" description="Transmission inertia in use after parameter_preset is applied">
      <Real unit="kg.m2"/>
    </ScalarVariable>
    <ScalarVariable name="effective_driveshaft_stiffness" valueReference="302" causality="calculatedParameter" variability="fixed" initial="calculated" description="Drive-shaft stiffness in use after parameter_preset is applied">
      <Real unit="N.m/rad"/>
    </ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <!-- Speeds, energies and flags are states: no direct feedthrough. -->
      <Unknown index="5" dependencies=""/>
      <Unknown index="6" dependencies=""/>
      <Unknown index="7" dependencies=""/>
      <Unknown index="8" dependencies=""/>
      <Unknown index="9" dependencies=""/>
      <!-- Accelerations see the road load, which sees the grade. -->
      <Unknown index="10" dependencies="4" dependenciesKind="dependent"/>
      <Unknown index="11" dependencies="4" dependenciesKind="dependent"/>
      <Unknown index="12" dependencies=""/>
      <Unknown index="13" dependencies=""/>
      <!-- Clutch torques (slipping: its own clamp force; locked: the constraint torque, which
           sees the other clutch's force) and the estimates built from the drum and transmission
           accelerations see the clamp forces. Throttle and grade act on the engine and vehicle
           inertias, which reach the clutches only through the shaft springs (states). -->
      <Unknown index="14" dependencies="2 3" dependenciesKind="dependent dependent"/>
      <Unknown index="15" dependencies="2 3" dependenciesKind="dependent dependent"/>
      <Unknown index="16" dependencies="2 3" dependenciesKind="dependent dependent"/>
      <Unknown index="17" dependencies="2 3" dependenciesKind="dependent dependent"/>
      <!-- The engine map is static: throttle feeds through (unless engine_torque_lag > 0). -->
      <Unknown index="18" dependencies="1" dependenciesKind="dependent"/>
      <Unknown index="19" dependencies=""/>
      <Unknown index="20" dependencies=""/>
      <Unknown index="21" dependencies=""/>
      <Unknown index="22" dependencies=""/>
      <Unknown index="23" dependencies=""/>
      <Unknown index="24" dependencies=""/>
      <Unknown index="25" dependencies=""/>
      <Unknown index="26" dependencies=""/>
      <Unknown index="27" dependencies="4" dependenciesKind="dependent"/>
      <Unknown index="28" dependencies="2" dependenciesKind="dependent"/>
      <Unknown index="29" dependencies="3" dependenciesKind="dependent"/>
      <Unknown index="30" dependencies=""/>
      <Unknown index="31" dependencies=""/>
      <Unknown index="32" dependencies=""/>
      <Unknown index="33" dependencies=""/>
      <Unknown index="34" dependencies=""/>
      <Unknown index="35" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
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
      <Unknown index="28"/>
      <Unknown index="29"/>
      <Unknown index="30"/>
      <Unknown index="31"/>
      <Unknown index="32"/>
      <Unknown index="33"/>
      <Unknown index="34"/>
      <Unknown index="35"/>
      <Unknown index="64"/>
      <Unknown index="65"/>
      <Unknown index="66"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
