<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="Accumulator"
  guid="{5f0c7a3e-2b64-4d1e-9c8a-7e3b1d6f0a42}"
  description="The smallest model on the FMI layer: y' = gain u, with none of the optional capabilities"
  generationTool="fmi-layer-tests"
  variableNamingConvention="flat"
  numberOfEventIndicators="0">

  <CoSimulation
    modelIdentifier="Accumulator"
    canHandleVariableCommunicationStepSize="true"
    canInterpolateInputs="false"
    maxOutputDerivativeOrder="0"
    canGetAndSetFMUstate="false"
    canSerializeFMUstate="false"
    providesDirectionalDerivative="false"/>

  <UnitDefinitions>
    <Unit name="1"><BaseUnit/></Unit>
  </UnitDefinitions>

  <LogCategories>
    <Category name="logEvents" description="Events"/>
    <Category name="logSteps" description="Each step with its rate, the model's own category"/>
    <Category name="logStatusWarning" description="Warnings"/>
    <Category name="logStatusError" description="Errors"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.1"/>

  <ModelVariables>
    <!-- 1 -->
    <ScalarVariable name="u" valueReference="1" causality="input" variability="continuous"
      description="The rate the output accumulates, per unit gain">
      <Real unit="1" start="0"/>
    </ScalarVariable>
    <!-- 2 -->
    <ScalarVariable name="gain" valueReference="2" causality="parameter" variability="fixed" initial="exact"
      description="The factor on the input">
      <Real unit="1" start="1"/>
    </ScalarVariable>
    <!-- 3 -->
    <ScalarVariable name="y" valueReference="3" causality="output" variability="continuous" initial="calculated"
      description="The accumulated input">
      <Real unit="1"/>
    </ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <Unknown index="3" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="3"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
