<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="FiveBarController" guid="{65f70e28-94b5-5c58-ac2d-006ded5a78cc}" description="Multi-model computed-torque controller of the five-bar robot, with its safety supervisor (controller/ C library)" author="fivebar-crossing project" version="1.0" generationTool="plant_fmu/tools/fmu_modeldesc.py" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="FiveBarController" canHandleVariableCommunicationStepSize="true" canGetAndSetFMUstate="true" canSerializeFMUstate="false" canNotUseMemoryManagementFunctions="true"><SourceFiles><File name="controller.c"/><File name="controller_model.c"/><File name="fivebar_mechanics.c"/><File name="fmi2.c"/><File name="fmu_layer.c"/><File name="mode_estimator.c"/><File name="models.c"/><File name="trajectory.c"/></SourceFiles></CoSimulation>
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
  <TypeDefinitions>
    <SimpleType name="CrossingState" description="Crossing state of the assembly-mode estimator (controller/README.md, Assembly mode)">
      <Enumeration>
        <Item name="approaching" value="0" description="No band passage yet: still in the start mode"/>
        <Item name="inBand" value="1" description="|kappa| &lt; modeKappaBand, or left the band and not yet decided"/>
        <Item name="crossed" value="2" description="Decided after a band passage: the other mode than at start"/>
        <Item name="returned" value="3" description="Decided after a band passage: back in the start mode"/>
      </Enumeration>
    </SimpleType>
  </TypeDefinitions>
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
    <ScalarVariable name="plantModel.geometry.d" valueReference="47" causality="parameter" variability="fixed" initial="exact" description="Controller model: distance A1A2"><Real unit="m" start="0.118"/></ScalarVariable>
    <ScalarVariable name="plantModel.geometry.l1" valueReference="48" causality="parameter" variability="fixed" initial="exact" description="Controller model: proximal length"><Real unit="m" start="0.09"/></ScalarVariable>
    <ScalarVariable name="plantModel.geometry.l2" valueReference="49" causality="parameter" variability="fixed" initial="exact" description="Controller model: distal length"><Real unit="m" start="0.09"/></ScalarVariable>
    <ScalarVariable name="plantModel.inertia.I1" valueReference="50" causality="parameter" variability="fixed" initial="exact" description="Controller model: proximal link + rotor inertia about Ai"><Real unit="kg.m2" start="0.00025"/></ScalarVariable>
    <ScalarVariable name="plantModel.inertia.m1" valueReference="51" causality="parameter" variability="fixed" initial="exact" description="Controller model: proximal mass (gravity)"><Real unit="kg" start="0.1"/></ScalarVariable>
    <ScalarVariable name="plantModel.inertia.s1" valueReference="52" causality="parameter" variability="fixed" initial="exact" description="Controller model: proximal COM distance (gravity)"><Real unit="m" start="0.03"/></ScalarVariable>
    <ScalarVariable name="plantModel.inertia.m2" valueReference="53" causality="parameter" variability="fixed" initial="exact" description="Controller model: distal mass"><Real unit="kg" start="0.05"/></ScalarVariable>
    <ScalarVariable name="plantModel.inertia.s2" valueReference="54" causality="parameter" variability="fixed" initial="exact" description="Controller model: distal COM distance from Bi"><Real unit="m" start="0.045"/></ScalarVariable>
    <ScalarVariable name="plantModel.inertia.I2" valueReference="55" causality="parameter" variability="fixed" initial="exact" description="Controller model: distal inertia about its COM"><Real unit="kg.m2" start="3.375e-05"/></ScalarVariable>
    <ScalarVariable name="plantModel.payload.mp" valueReference="56" causality="parameter" variability="fixed" initial="exact" description="Controller model: payload mass at C"><Real unit="kg" start="0.2"/></ScalarVariable>
    <ScalarVariable name="plantModel.friction.fv" valueReference="57" causality="parameter" variability="fixed" initial="exact" description="Controller model: viscous friction"><Real unit="N.m.s/rad" start="0.002"/></ScalarVariable>
    <ScalarVariable name="plantModel.friction.fc" valueReference="58" causality="parameter" variability="fixed" initial="exact" description="Controller model: Coulomb friction"><Real unit="N.m" start="0.005"/></ScalarVariable>
    <ScalarVariable name="plantModel.friction.vSmooth" valueReference="59" causality="parameter" variability="fixed" initial="exact" description="Controller model: Coulomb smoothing velocity"><Real unit="rad/s" start="0.01"/></ScalarVariable>
    <ScalarVariable name="plantModel.gravity.g" valueReference="60" causality="parameter" variability="fixed" initial="exact" description="Controller model: gravity"><Real unit="m/s2" start="9.81"/></ScalarVariable>
    <ScalarVariable name="plantModel.gravity.tilt" valueReference="61" causality="parameter" variability="fixed" initial="exact" description="Controller model: tilt of the robot plane"><Real unit="rad" start="0.0"/></ScalarVariable>
    <ScalarVariable name="plantModel.workingMode[1]" valueReference="62" causality="parameter" variability="fixed" initial="exact" description="Controller model: working mode of leg 1 (+1/-1)"><Integer start="1"/></ScalarVariable>
    <ScalarVariable name="plantModel.workingMode[2]" valueReference="63" causality="parameter" variability="fixed" initial="exact" description="Controller model: working mode of leg 2 (+1/-1)"><Integer start="-1"/></ScalarVariable>
    <ScalarVariable name="steps" valueReference="64" causality="output" variability="discrete" initial="calculated" description="Control steps since initialization"><Integer/></ScalarVariable>
    <ScalarVariable name="staleSteps" valueReference="65" causality="parameter" variability="fixed" initial="exact" description="Stale measurement: trip when some q[i] repeats bit for bit this many steps in a row while |qdRef[i]| &gt; staleQdRefMin (0 = off)"><Integer start="20"/></ScalarVariable>
    <ScalarVariable name="staleQdRefMin" valueReference="66" causality="parameter" variability="fixed" initial="exact" description="Reference speed |qdRef[i]| above which a repeated q[i] counts as stale"><Real unit="rad/s" start="0.05"/></ScalarVariable>
    <ScalarVariable name="trajectory.file" valueReference="67" causality="parameter" variability="fixed" initial="exact" description="Trajectory CSV read at exitInitializationMode: an absolute path, a relative path (resolved against the process's working directory) or a file: URI; empty = resources/trajectory.csv"><String start=""/></ScalarVariable>
    <ScalarVariable name="modeEstimate" valueReference="68" causality="output" variability="discrete" initial="calculated" description="Assembly mode of the robot as the controller takes it: +1, -1, or 0 while undecided (estimator on; with it off: the sign of the DGM branch closest to the reference)"><Integer min="-1" max="1"/></ScalarVariable>
    <ScalarVariable name="modeConfidence" valueReference="69" causality="output" variability="continuous" initial="calculated" description="Confidence in modeEstimate, in [0, 1] (posterior of the estimate; 0 when undecided or with the estimator off)"><Real unit="1"/></ScalarVariable>
    <ScalarVariable name="crossingState" valueReference="70" causality="output" variability="discrete" initial="calculated" description="Crossing state of the assembly-mode estimator (enumeration CrossingState; approaching while the estimator is off)"><Enumeration declaredType="CrossingState"/></ScalarVariable>
    <ScalarVariable name="modeEstimator" valueReference="71" causality="parameter" variability="fixed" initial="exact" description="Estimate the assembly mode from the joint motion, use its DGM branch (simplified model only while undecided) and trip faultCode 12 (failed crossing) when it differs from the reference's mode"><Boolean start="false"/></ScalarVariable>
    <ScalarVariable name="modeWindow" valueReference="72" causality="parameter" variability="fixed" initial="exact" description="Estimator fit window, samples"><Integer min="4" max="200" start="20"/></ScalarVariable>
    <ScalarVariable name="modeSigmaQ" valueReference="73" causality="parameter" variability="fixed" initial="exact" description="Encoder noise standard deviation assumed by the estimator (17-bit quantization: 2 pi / 2^17 / sqrt(12))"><Real unit="rad" start="1.3838190950273268e-05"/></ScalarVariable>
    <ScalarVariable name="modeDecideLlr" valueReference="74" causality="parameter" variability="fixed" initial="exact" description="Log-likelihood ratio that decides the mode after a band passage"><Real unit="1" start="9.2"/></ScalarVariable>
    <ScalarVariable name="modeKappaBand" valueReference="75" causality="parameter" variability="fixed" initial="exact" description="|kappa| below which the estimator does not tell the modes apart (undecided)"><Real unit="1" start="0.15"/></ScalarVariable>
    <ScalarVariable name="modeDelaySteps" valueReference="76" causality="parameter" variability="fixed" initial="exact" description="Samples between a torque command and the plant receiving it (the estimator's torque delay)"><Integer min="0" max="7" start="1"/></ScalarVariable>
    <ScalarVariable name="modeRefMargin" valueReference="77" causality="parameter" variability="fixed" initial="exact" description="Failed crossing: the reference's |kappa| exceeds modeKappaBand + this and its mode differs from the robot's"><Real unit="1" start="0.05"/></ScalarVariable>
    <ScalarVariable name="modeCertainMargin" valueReference="78" causality="parameter" variability="fixed" initial="exact" description="Failed crossing when the mode is certain (read by the passive-joint sensor, or |kappa| never near 0 since it was known): the reference past kappa = 0 by this, in the other mode"><Real unit="1" start="0.05"/></ScalarVariable>
    <ScalarVariable name="modeCertainHorizon" valueReference="79" causality="parameter" variability="fixed" initial="exact" description="... unless the measured |kappa| would reach 0 within this at its rate over the last 5 samples (a late crossing, not yet a failed one)"><Real unit="s" start="0.05"/></ScalarVariable>
    <ScalarVariable name="modeCertainKappa" valueReference="80" causality="parameter" variability="fixed" initial="exact" description="Floor of the bound on |kappa| below which the mode may have changed (the bound adds 3x the recent per-sample step of |kappa|); in (0, modeKappaBand)"><Real unit="1" start="0.02"/></ScalarVariable>
    <ScalarVariable name="failedCrossingReaction" valueReference="81" causality="parameter" variability="fixed" initial="exact" description="Reaction to a failed crossing: 0 = stop (zero torque), 1 = hold a pose in the true mode off the singularity (fbc_hold_target) with that mode's model"><Integer min="0" max="1" start="0"/></ScalarVariable>
    <ScalarVariable name="modeConfirm" valueReference="82" causality="parameter" variability="fixed" initial="exact" description="Decisive windows of one sign (none of the other between them) that the estimator needs to decide"><Integer min="1" max="200" start="3"/></ScalarVariable>
    <ScalarVariable name="modeFitExtra" valueReference="83" causality="parameter" variability="fixed" initial="exact" description="The estimator's window fit: 0 plain, 1 a free gain on the predicted motion, 2 a free constant acceleration per axis (absorbs a torque offset: friction, payload), 3 plain with a torque offset calibrated where the mode is known"><Integer min="0" max="3" start="2"/></ScalarVariable>
    <ScalarVariable name="modeDecision" valueReference="84" causality="parameter" variability="fixed" initial="exact" description="How the estimator decides after a band passage: 0 = window (the full window's fit), 1 = sequential (the fit grows sample by sample from the band exit until it is the full window)"><Integer min="0" max="1" start="0"/></ScalarVariable>
    <ScalarVariable name="passiveSensor" valueReference="85" causality="parameter" variability="fixed" initial="exact" description="A passive-joint sensor is fitted: passiveAngle is read at every control step, the assembly mode is read from it (not inferred) and the estimate cross-checked against it"><Boolean start="false"/></ScalarVariable>
    <ScalarVariable name="passiveAngle" valueReference="86" causality="input" variability="continuous" description="Measured absolute angle of distal link 1 (the passive-joint sensor; used only when passiveSensor = true; set it with q and qd at every communication point)"><Real unit="rad" start="0.0"/></ScalarVariable>
    <ScalarVariable name="modeAppliedTorque" valueReference="87" causality="parameter" variability="fixed" initial="exact" description="The estimator takes the torque that acted on the plant from tauApplied (measured, e.g. CiA 402 0x6077 torque actual value), not from its own delayed commands: tauApplied must then be finite at every control step"><Boolean start="false"/></ScalarVariable>
    <ScalarVariable name="tauApplied[1]" valueReference="88" causality="input" variability="continuous" description="Measured torque of drive 1 that acted over the last communication step (ending at the current time; used only when modeAppliedTorque = true; set it with q and qd)"><Real unit="N.m" start="0.0"/></ScalarVariable>
    <ScalarVariable name="tauApplied[2]" valueReference="89" causality="input" variability="continuous" description="Measured torque of drive 2 that acted over the last communication step (ending at the current time; used only when modeAppliedTorque = true; set it with q and qd)"><Real unit="N.m" start="0.0"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="6" dependencies="2 3 4 5 87 89 90"/>
      <Unknown index="7" dependencies="2 3 4 5 87 89 90"/>
      <Unknown index="8" dependencies="2 3 4 5 87 89 90"/>
      <Unknown index="9" dependencies="2 3 4 5 87 89 90"/>
      <Unknown index="10" dependencies="2 3 4 5 87 89 90"/>
      <Unknown index="11" dependencies="2 3 4 5 87 89 90"/>
      <Unknown index="12" dependencies="2 3 4 5 87 89 90"/>
      <Unknown index="13" dependencies="2 3 4 5 87 89 90"/>
      <Unknown index="14" dependencies="2 3 4 5 87 89 90"/>
      <Unknown index="15" dependencies="2 3 4 5 87 89 90"/>
      <Unknown index="16" dependencies="2 3 4 5 87 89 90"/>
      <Unknown index="17" dependencies="2 3 4 5 87 89 90"/>
      <Unknown index="18" dependencies="2 3 4 5 87 89 90"/>
      <Unknown index="19" dependencies="2 3 4 5 87 89 90"/>
      <Unknown index="20" dependencies="2 3 4 5 87 89 90"/>
      <Unknown index="21" dependencies="2 3 4 5 87 89 90"/>
      <Unknown index="22" dependencies="2 3 4 5 87 89 90"/>
      <Unknown index="23" dependencies="2 3 4 5 87 89 90"/>
      <Unknown index="24" dependencies="2 3 4 5 87 89 90"/>
      <Unknown index="25" dependencies="2 3 4 5 87 89 90"/>
      <Unknown index="26" dependencies="2 3 4 5 87 89 90"/>
      <Unknown index="65" dependencies="2 3 4 5 87 89 90"/>
      <Unknown index="69" dependencies="2 3 4 5 87 89 90"/>
      <Unknown index="70" dependencies="2 3 4 5 87 89 90"/>
      <Unknown index="71" dependencies="2 3 4 5 87 89 90"/>
    </Outputs>
    <InitialUnknowns>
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
      <Unknown index="65" dependencies=""/>
      <Unknown index="69" dependencies=""/>
      <Unknown index="70" dependencies=""/>
      <Unknown index="71" dependencies=""/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
