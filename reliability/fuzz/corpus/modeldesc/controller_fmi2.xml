<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="FiveBarController" guid="{8d0f3c51-2a7e-4b9c-9e14-6f5a2b7c3d90}" description="Multi-model computed-torque controller of the five-bar robot, with its safety supervisor (controller/ C library)" author="fivebar-crossing project" version="1.0" generationTool="plant_fmu/tools/fmu_modeldesc.py" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="FiveBarController" canHandleVariableCommunicationStepSize="true" canGetAndSetFMUstate="true" canSerializeFMUstate="false"/>
  <UnitDefinitions>
    <Unit name="1"><BaseUnit/></Unit>
    <Unit name="N.m"><BaseUnit kg="1" m="2" s="-2"/></Unit>
    <Unit name="N.m.s/rad"><BaseUnit kg="1" m="2" s="-1" rad="-1"/></Unit>
    <Unit name="kg"><BaseUnit kg="1"/></Unit>
    <Unit name="kg.m2"><BaseUnit kg="1" m="2"/></Unit>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/></Unit>
    <Unit name="rad/s"><BaseUnit rad="1" s="-1"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logStatusError" description="Errors: bad input, wrong call sequence, solver failure"/>
    <Category name="logStatusWarning" description="Warnings"/>
    <Category name="logCalls" description="One line per FMI function call"/>
    <Category name="logEvents" description="Model information: initialization, solver statistics"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="1.0" stepSize="0.001"/>
  <ModelVariables>
    <ScalarVariable name="time" valueReference="0" causality="independent" variability="continuous" description="Simulation time"><Real unit="s"/></ScalarVariable>
    <ScalarVariable name="q[1]" valueReference="1" causality="input" variability="continuous" description="Measured actuated angle 1"><Real unit="rad" start="0.0"/></ScalarVariable>
    <ScalarVariable name="q[2]" valueReference="2" causality="input" variability="continuous" description="Measured actuated angle 2"><Real unit="rad" start="0.0"/></ScalarVariable>
    <ScalarVariable name="qd[1]" valueReference="3" causality="input" variability="continuous" description="Measured actuated velocity 1"><Real unit="rad/s" start="0.0"/></ScalarVariable>
    <ScalarVariable name="qd[2]" valueReference="4" causality="input" variability="continuous" description="Measured actuated velocity 2"><Real unit="rad/s" start="0.0"/></ScalarVariable>
    <ScalarVariable name="tau[1]" valueReference="5" causality="output" variability="discrete" initial="calculated" description="Torque command 1 after saturation (0 on a fault)"><Real unit="N.m"/></ScalarVariable>
    <ScalarVariable name="tau[2]" valueReference="6" causality="output" variability="discrete" initial="calculated" description="Torque command 2 after saturation (0 on a fault)"><Real unit="N.m"/></ScalarVariable>
    <ScalarVariable name="tauDemand[1]" valueReference="7" causality="output" variability="discrete" initial="calculated" description="Torque demanded by the law on axis 1, before saturation"><Real unit="N.m"/></ScalarVariable>
    <ScalarVariable name="tauDemand[2]" valueReference="8" causality="output" variability="discrete" initial="calculated" description="Torque demanded by the law on axis 2, before saturation"><Real unit="N.m"/></ScalarVariable>
    <ScalarVariable name="activeModel" valueReference="9" causality="output" variability="discrete" initial="calculated" description="Model used this step: -1 none (fault), 0 full, 1 simplified, 2 blend"><Integer/></ScalarVariable>
    <ScalarVariable name="blendWeight" valueReference="10" causality="output" variability="discrete" initial="calculated" description="Weight of the full model (1 = full, 0 = simplified)"><Real unit="1"/></ScalarVariable>
    <ScalarVariable name="faultCode" valueReference="11" causality="output" variability="discrete" initial="calculated" description="Latched supervisor fault (0 = none; table in controller/README.md)"><Integer/></ScalarVariable>
    <ScalarVariable name="saturated[1]" valueReference="12" causality="output" variability="discrete" initial="calculated" description="Axis 1 torque clipped at tauMax this step"><Boolean/></ScalarVariable>
    <ScalarVariable name="saturated[2]" valueReference="13" causality="output" variability="discrete" initial="calculated" description="Axis 2 torque clipped at tauMax this step"><Boolean/></ScalarVariable>
    <ScalarVariable name="qRef[1]" valueReference="14" causality="output" variability="discrete" initial="calculated" description="Reference angle 1"><Real unit="rad"/></ScalarVariable>
    <ScalarVariable name="qRef[2]" valueReference="15" causality="output" variability="discrete" initial="calculated" description="Reference angle 2"><Real unit="rad"/></ScalarVariable>
    <ScalarVariable name="qdRef[1]" valueReference="16" causality="output" variability="discrete" initial="calculated" description="Reference velocity 1"><Real unit="rad/s"/></ScalarVariable>
    <ScalarVariable name="qdRef[2]" valueReference="17" causality="output" variability="discrete" initial="calculated" description="Reference velocity 2"><Real unit="rad/s"/></ScalarVariable>
    <ScalarVariable name="ee.xRef" valueReference="18" causality="output" variability="discrete" initial="calculated" description="Reference end-effector x"><Real unit="m"/></ScalarVariable>
    <ScalarVariable name="ee.yRef" valueReference="19" causality="output" variability="discrete" initial="calculated" description="Reference end-effector y"><Real unit="m"/></ScalarVariable>
    <ScalarVariable name="kappaRef" valueReference="20" causality="output" variability="discrete" initial="calculated" description="Reference kappa = sin(phi2 - phi1)"><Real unit="1"/></ScalarVariable>
    <ScalarVariable name="kappa" valueReference="21" causality="output" variability="discrete" initial="calculated" description="Measured kappa (DGM branch closest to the reference)"><Real unit="1"/></ScalarVariable>
    <ScalarVariable name="ee.x" valueReference="22" causality="output" variability="discrete" initial="calculated" description="Measured end-effector x from the DGM"><Real unit="m"/></ScalarVariable>
    <ScalarVariable name="ee.y" valueReference="23" causality="output" variability="discrete" initial="calculated" description="Measured end-effector y from the DGM"><Real unit="m"/></ScalarVariable>
    <ScalarVariable name="error[1]" valueReference="24" causality="output" variability="discrete" initial="calculated" description="Tracking error q_ref - q on axis 1"><Real unit="rad"/></ScalarVariable>
    <ScalarVariable name="error[2]" valueReference="25" causality="output" variability="discrete" initial="calculated" description="Tracking error q_ref - q on axis 2"><Real unit="rad"/></ScalarVariable>
    <ScalarVariable name="variant" valueReference="26" causality="parameter" variability="fixed" initial="exact" description="Inverse dynamic model: 0 full, 1 simplified, 2 multimodel"><Integer min="0" max="2" start="2"/></ScalarVariable>
    <ScalarVariable name="kp[1]" valueReference="27" causality="parameter" variability="fixed" initial="exact" description="Outer-loop position gain axis 1, Kp = wn^2 (1/s^2)"><Real start="3600.0"/></ScalarVariable>
    <ScalarVariable name="kp[2]" valueReference="28" causality="parameter" variability="fixed" initial="exact" description="Outer-loop position gain axis 2, Kp = wn^2 (1/s^2)"><Real start="3600.0"/></ScalarVariable>
    <ScalarVariable name="kd[1]" valueReference="29" causality="parameter" variability="fixed" initial="exact" description="Outer-loop velocity gain axis 1, Kd = 2 zeta wn (1/s)"><Real start="120.0"/></ScalarVariable>
    <ScalarVariable name="kd[2]" valueReference="30" causality="parameter" variability="fixed" initial="exact" description="Outer-loop velocity gain axis 2, Kd = 2 zeta wn (1/s)"><Real start="120.0"/></ScalarVariable>
    <ScalarVariable name="kappaOn" valueReference="31" causality="parameter" variability="fixed" initial="exact" description="Full model above this |kappa|"><Real unit="1" start="0.25"/></ScalarVariable>
    <ScalarVariable name="kappaOff" valueReference="32" causality="parameter" variability="fixed" initial="exact" description="Simplified model below this |kappa|"><Real unit="1" start="0.2"/></ScalarVariable>
    <ScalarVariable name="blend" valueReference="33" causality="parameter" variability="fixed" initial="exact" description="Smooth blend of the models between kappaOff and kappaOn (else hysteresis switch)"><Boolean start="true"/></ScalarVariable>
    <ScalarVariable name="ffAdvance" valueReference="34" causality="parameter" variability="fixed" initial="exact" description="Feedforward acceleration read at t + ffAdvance (1.5e-3 centres it for 1 kHz + one sample of delay)"><Real unit="s" start="0.0"/></ScalarVariable>
    <ScalarVariable name="tauMax[1]" valueReference="35" causality="parameter" variability="fixed" initial="exact" description="Torque saturation axis 1"><Real unit="N.m" start="1.5"/></ScalarVariable>
    <ScalarVariable name="tauMax[2]" valueReference="36" causality="parameter" variability="fixed" initial="exact" description="Torque saturation axis 2"><Real unit="N.m" start="1.5"/></ScalarVariable>
    <ScalarVariable name="qMin[1]" valueReference="37" causality="parameter" variability="fixed" initial="exact" description="Position limit (lower) axis 1"><Real unit="rad" start="-6.283185307179586"/></ScalarVariable>
    <ScalarVariable name="qMin[2]" valueReference="38" causality="parameter" variability="fixed" initial="exact" description="Position limit (lower) axis 2"><Real unit="rad" start="-6.283185307179586"/></ScalarVariable>
    <ScalarVariable name="qMax[1]" valueReference="39" causality="parameter" variability="fixed" initial="exact" description="Position limit (upper) axis 1"><Real unit="rad" start="6.283185307179586"/></ScalarVariable>
    <ScalarVariable name="qMax[2]" valueReference="40" causality="parameter" variability="fixed" initial="exact" description="Position limit (upper) axis 2"><Real unit="rad" start="6.283185307179586"/></ScalarVariable>
    <ScalarVariable name="qdMax[1]" valueReference="41" causality="parameter" variability="fixed" initial="exact" description="Velocity limit axis 1"><Real unit="rad/s" start="50.0"/></ScalarVariable>
    <ScalarVariable name="qdMax[2]" valueReference="42" causality="parameter" variability="fixed" initial="exact" description="Velocity limit axis 2"><Real unit="rad/s" start="50.0"/></ScalarVariable>
    <ScalarVariable name="followingErrorMax" valueReference="43" causality="parameter" variability="fixed" initial="exact" description="Trip on |q_ref - q|"><Real unit="rad" start="0.1"/></ScalarVariable>
    <ScalarVariable name="type1Min" valueReference="44" causality="parameter" variability="fixed" initial="exact" description="Trip when min |sin(phi_i - q_i)| falls below this"><Real unit="1" start="0.02"/></ScalarVariable>
    <ScalarVariable name="b1b2Min" valueReference="45" causality="parameter" variability="fixed" initial="exact" description="Trip when |B1B2| falls below this"><Real unit="m" start="0.005"/></ScalarVariable>
    <ScalarVariable name="trajTol" valueReference="46" causality="parameter" variability="fixed" initial="exact" description="Tolerance of the trajectory's q against IGM(x, y) at load"><Real unit="rad" start="1e-06"/></ScalarVariable>
    <ScalarVariable name="model.geometry.d" valueReference="47" causality="parameter" variability="fixed" initial="exact" description="Controller model: distance A1A2"><Real unit="m" start="0.118"/></ScalarVariable>
    <ScalarVariable name="model.geometry.l1" valueReference="48" causality="parameter" variability="fixed" initial="exact" description="Controller model: proximal length"><Real unit="m" start="0.09"/></ScalarVariable>
    <ScalarVariable name="model.geometry.l2" valueReference="49" causality="parameter" variability="fixed" initial="exact" description="Controller model: distal length"><Real unit="m" start="0.09"/></ScalarVariable>
    <ScalarVariable name="model.inertia.I1" valueReference="50" causality="parameter" variability="fixed" initial="exact" description="Controller model: proximal link + rotor inertia about Ai"><Real unit="kg.m2" start="0.00025"/></ScalarVariable>
    <ScalarVariable name="model.inertia.m1" valueReference="51" causality="parameter" variability="fixed" initial="exact" description="Controller model: proximal mass (gravity)"><Real unit="kg" start="0.1"/></ScalarVariable>
    <ScalarVariable name="model.inertia.s1" valueReference="52" causality="parameter" variability="fixed" initial="exact" description="Controller model: proximal COM distance (gravity)"><Real unit="m" start="0.03"/></ScalarVariable>
    <ScalarVariable name="model.inertia.m2" valueReference="53" causality="parameter" variability="fixed" initial="exact" description="Controller model: distal mass"><Real unit="kg" start="0.05"/></ScalarVariable>
    <ScalarVariable name="model.inertia.s2" valueReference="54" causality="parameter" variability="fixed" initial="exact" description="Controller model: distal COM distance from Bi"><Real unit="m" start="0.045"/></ScalarVariable>
    <ScalarVariable name="model.inertia.I2" valueReference="55" causality="parameter" variability="fixed" initial="exact" description="Controller model: distal inertia about its COM"><Real unit="kg.m2" start="3.375e-05"/></ScalarVariable>
    <ScalarVariable name="model.payload.mp" valueReference="56" causality="parameter" variability="fixed" initial="exact" description="Controller model: payload mass at C"><Real unit="kg" start="0.2"/></ScalarVariable>
    <ScalarVariable name="model.friction.fv" valueReference="57" causality="parameter" variability="fixed" initial="exact" description="Controller model: viscous friction"><Real unit="N.m.s/rad" start="0.002"/></ScalarVariable>
    <ScalarVariable name="model.friction.fc" valueReference="58" causality="parameter" variability="fixed" initial="exact" description="Controller model: Coulomb friction"><Real unit="N.m" start="0.005"/></ScalarVariable>
    <ScalarVariable name="model.friction.vSmooth" valueReference="59" causality="parameter" variability="fixed" initial="exact" description="Controller model: Coulomb smoothing velocity"><Real unit="rad/s" start="0.01"/></ScalarVariable>
    <ScalarVariable name="model.gravity.g" valueReference="60" causality="parameter" variability="fixed" initial="exact" description="Controller model: gravity"><Real unit="m/s2" start="9.81"/></ScalarVariable>
    <ScalarVariable name="model.gravity.tilt" valueReference="61" causality="parameter" variability="fixed" initial="exact" description="Controller model: tilt of the robot plane"><Real unit="rad" start="0.0"/></ScalarVariable>
    <ScalarVariable name="model.workingMode[1]" valueReference="62" causality="parameter" variability="fixed" initial="exact" description="Controller model: working mode of leg 1 (+1/-1)"><Integer start="1"/></ScalarVariable>
    <ScalarVariable name="model.workingMode[2]" valueReference="63" causality="parameter" variability="fixed" initial="exact" description="Controller model: working mode of leg 2 (+1/-1)"><Integer start="-1"/></ScalarVariable>
    <ScalarVariable name="steps" valueReference="64" causality="output" variability="discrete" initial="calculated" description="Control steps since initialization"><Integer/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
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
      <Unknown index="65"/>
    </Outputs>
    <InitialUnknowns>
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
      <Unknown index="65"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
