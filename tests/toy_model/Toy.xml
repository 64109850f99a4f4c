<?xml version="1.0" encoding="UTF-8"?>
<!--
  A test-only fourth model (cargo feature `toy-model`): a first-order lag y' = (K u - y)/tau.
  It proves that a model is its XML, its folder and one argument of export_models! in src/lib.rs:
  with the feature, build.rs reads this file, the library serves it, and it goes through
  packaging, the conformance matrix, the fuzzers and fmpy validate (tests/toy_model.rs) with no
  other file knowing it. It is never shipped.
-->
<fmiModelDescription
  fmiVersion="2.0"
  modelName="Toy"
  guid="{eee03300-5097-3fd6-f94d-c18349dfd773}"
  description="First-order lag y' = (gain input_signal - output)/time_constant, stepped exactly (test-only)"
  author="dct-fmu"
  version="0.1.0"
  generationTool="dct-fmu"
  variableNamingConvention="flat"
  numberOfEventIndicators="0">

  <CoSimulation
    modelIdentifier="Toy"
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
  </UnitDefinitions>

  <TypeDefinitions>
    <SimpleType name="StartMode" description="Where the output starts">
      <Enumeration>
        <Item name="given" value="1" description="At initial_output"/>
        <Item name="steady" value="2" description="At the steady state gain input_signal of the start input"/>
      </Enumeration>
    </SimpleType>
  </TypeDefinitions>

  <LogCategories>
    <Category name="logStatusError" description="Errors"/>
    <Category name="logStatusWarning" description="Warnings"/>
    <Category name="logStatusDiscard" description="Discarded steps"/>
    <Category name="logEvents" description="Events"/>
    <Category name="logCalls" description="Every FMI call"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="2" tolerance="1e-6" stepSize="1e-2"/>

  <ModelVariables>
    <!-- 1 --><ScalarVariable name="input_signal" valueReference="1" causality="input" variability="continuous" description="u">
      <Real unit="1" start="0"/>
    </ScalarVariable>
    <!-- 2 --><ScalarVariable name="output" valueReference="2" causality="output" variability="continuous" initial="calculated" description="y">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- 3 --><ScalarVariable name="settled" valueReference="3" causality="output" variability="discrete" initial="calculated" description="|gain input_signal - output| within settle_tolerance">
      <Boolean/>
    </ScalarVariable>
    <!-- 4 --><ScalarVariable name="time_constant" valueReference="4" causality="parameter" variability="fixed" description="tau">
      <Real unit="s" min="1e-3" max="100" start="0.5"/>
    </ScalarVariable>
    <!-- 5 --><ScalarVariable name="gain" valueReference="5" causality="parameter" variability="tunable" description="K">
      <Real unit="1" min="-100" max="100" start="2"/>
    </ScalarVariable>
    <!-- 6 --><ScalarVariable name="initial_output" valueReference="6" causality="parameter" variability="fixed" description="y(t0) when start_mode = given">
      <Real unit="1" min="-1e6" max="1e6" start="0"/>
    </ScalarVariable>
    <!-- 7 --><ScalarVariable name="start_mode" valueReference="7" causality="parameter" variability="fixed" description="Where the output starts">
      <Enumeration declaredType="StartMode" start="1"/>
    </ScalarVariable>
    <!-- 8 --><ScalarVariable name="settle_tolerance" valueReference="8" causality="parameter" variability="fixed" description="Band of settled">
      <Real unit="1" min="0" max="1e3" start="1e-3"/>
    </ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <!-- The outputs are the state: no direct feedthrough. -->
      <Unknown index="2" dependencies=""/>
      <Unknown index="3" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="2" dependencies="1 5 6 7"/>
      <Unknown index="3" dependencies="1 5 6 7 8"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
