<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="FiveBar" guid="{c075de03-915a-5520-b2db-34dbed86e712}" description="Planar five-bar parallel robot in full coordinates (index-2 GGL DAE on SUNDIALS IDA, or its index-1 ODE with projection on SUNDIALS ARKODE: fixed-step RK4, the default, or Dormand-Prince 5(4)); passes through Type 2 singularities" author="fivebar-crossing project" version="1.0" generationTool="plant_fmu/tools/fmu_modeldesc.py" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="FiveBar" canHandleVariableCommunicationStepSize="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" canNotUseMemoryManagementFunctions="true"><SourceFiles><File name="fivebar_equations.c"/><File name="fivebar_erk.c"/><File name="fivebar_ida.c"/><File name="fivebar_mechanics.c"/><File name="fivebar_model.c"/><File name="fmi2.c"/><File name="fmu_layer.c"/><File name="small_dense_ls.c"/><File name="sundials_src/arkode.c"/><File name="sundials_src/arkode_adapt.c"/><File name="sundials_src/arkode_butcher.c"/><File name="sundials_src/arkode_butcher_erk.c"/><File name="sundials_src/arkode_erkstep.c"/><File name="sundials_src/arkode_erkstep_io.c"/><File name="sundials_src/arkode_interp.c"/><File name="sundials_src/arkode_io.c"/><File name="sundials_src/arkode_root.c"/><File name="sundials_src/ida.c"/><File name="sundials_src/ida_ic.c"/><File name="sundials_src/ida_io.c"/><File name="sundials_src/ida_ls.c"/><File name="sundials_src/ida_nls.c"/><File name="sundials_src/nvector_serial.c"/><File name="sundials_src/sundials_band.c"/><File name="sundials_src/sundials_context.c"/><File name="sundials_src/sundials_dense.c"/><File name="sundials_src/sundials_futils.c"/><File name="sundials_src/sundials_linearsolver.c"/><File name="sundials_src/sundials_logger.c"/><File name="sundials_src/sundials_math.c"/><File name="sundials_src/sundials_matrix.c"/><File name="sundials_src/sundials_memory.c"/><File name="sundials_src/sundials_nonlinearsolver.c"/><File name="sundials_src/sundials_nvector.c"/><File name="sundials_src/sundials_nvector_senswrapper.c"/><File name="sundials_src/sundials_version.c"/><File name="sundials_src/sunlinsol_dense.c"/><File name="sundials_src/sunmatrix_band.c"/><File name="sundials_src/sunmatrix_dense.c"/><File name="sundials_src/sunnonlinsol_newton.c"/></SourceFiles></CoSimulation>
  <UnitDefinitions>
    <Unit name="1"><BaseUnit/></Unit>
    <Unit name="J"><BaseUnit kg="1" m="2" s="-2"/></Unit>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="N.m"><BaseUnit kg="1" m="2" s="-2"/></Unit>
    <Unit name="N.m.s/rad"><BaseUnit kg="1" m="2" s="-1" rad="-1"/></Unit>
    <Unit name="kg"><BaseUnit kg="1"/></Unit>
    <Unit name="kg.m2"><BaseUnit kg="1" m="2"/></Unit>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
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
  <DefaultExperiment startTime="0.0" stopTime="2.0" stepSize="0.001"/>
  <ModelVariables>
    <ScalarVariable name="time" valueReference="0" causality="independent" variability="continuous" description="Simulation time"><Real unit="s"/></ScalarVariable>
    <ScalarVariable name="tau[1]" valueReference="1" causality="input" variability="continuous" description="Motor torque command, joint 1 (saturated at drive.tauMax)"><Real unit="N.m" start="0.0"/></ScalarVariable>
    <ScalarVariable name="tau[2]" valueReference="2" causality="input" variability="continuous" description="Motor torque command, joint 2 (saturated at drive.tauMax)"><Real unit="N.m" start="0.0"/></ScalarVariable>
    <ScalarVariable name="q[1]" valueReference="3" causality="output" variability="continuous" initial="calculated" description="Actuated angle 1 as the encoder reports it (quantized if encoder.countsPerRev &gt; 0)"><Real unit="rad"/></ScalarVariable>
    <ScalarVariable name="q[2]" valueReference="4" causality="output" variability="continuous" initial="calculated" description="Actuated angle 2 as the encoder reports it (quantized if encoder.countsPerRev &gt; 0)"><Real unit="rad"/></ScalarVariable>
    <ScalarVariable name="qd[1]" valueReference="5" causality="output" variability="continuous" initial="calculated" description="Actuated joint velocity 1"><Real unit="rad/s"/></ScalarVariable>
    <ScalarVariable name="qd[2]" valueReference="6" causality="output" variability="continuous" initial="calculated" description="Actuated joint velocity 2"><Real unit="rad/s"/></ScalarVariable>
    <ScalarVariable name="phi[1]" valueReference="7" causality="output" variability="continuous" initial="calculated" description="Absolute angle of distal link 1 (from the x axis)"><Real unit="rad"/></ScalarVariable>
    <ScalarVariable name="phi[2]" valueReference="8" causality="output" variability="continuous" initial="calculated" description="Absolute angle of distal link 2 (from the x axis)"><Real unit="rad"/></ScalarVariable>
    <ScalarVariable name="ee.x" valueReference="9" causality="output" variability="continuous" initial="calculated" description="End-effector C, x (computed along leg 1)"><Real unit="m"/></ScalarVariable>
    <ScalarVariable name="ee.y" valueReference="10" causality="output" variability="continuous" initial="calculated" description="End-effector C, y (computed along leg 1)"><Real unit="m"/></ScalarVariable>
    <ScalarVariable name="kappa" valueReference="11" causality="output" variability="continuous" initial="calculated" description="sin(phi2 - phi1): signed Type 2 measure, sign = assembly mode"><Real unit="1"/></ScalarVariable>
    <ScalarVariable name="constraint.residual" valueReference="12" causality="output" variability="continuous" initial="calculated" description="Norm of the loop-closure position residual |Phi(p)| of the reported state"><Real unit="m"/></ScalarVariable>
    <ScalarVariable name="energy.kinetic" valueReference="13" causality="output" variability="continuous" initial="calculated" description="Kinetic energy"><Real unit="J"/></ScalarVariable>
    <ScalarVariable name="q0[1]" valueReference="14" causality="parameter" variability="fixed" initial="exact" description="Initial actuated angle 1 (default: C = (0, 0.12) m with the reference working modes)"><Real unit="rad" start="1.8472594687358428"/></ScalarVariable>
    <ScalarVariable name="q0[2]" valueReference="15" causality="parameter" variability="fixed" initial="exact" description="Initial actuated angle 2"><Real unit="rad" start="1.2943331848539505"/></ScalarVariable>
    <ScalarVariable name="qd0[1]" valueReference="16" causality="parameter" variability="fixed" initial="exact" description="Initial actuated velocity 1"><Real unit="rad/s" start="0.0"/></ScalarVariable>
    <ScalarVariable name="qd0[2]" valueReference="17" causality="parameter" variability="fixed" initial="exact" description="Initial actuated velocity 2"><Real unit="rad/s" start="0.0"/></ScalarVariable>
    <ScalarVariable name="assemblyMode0" valueReference="18" causality="parameter" variability="fixed" initial="exact" description="Initial assembly mode a = +1 or -1 of the direct geometric model (= sign of kappa)"><Integer min="-1" max="1" start="1"/></ScalarVariable>
    <ScalarVariable name="friction.fv" valueReference="19" causality="parameter" variability="fixed" initial="exact" description="Viscous friction coefficient at each actuated joint"><Real unit="N.m.s/rad" start="0.002"/></ScalarVariable>
    <ScalarVariable name="friction.fc" valueReference="20" causality="parameter" variability="fixed" initial="exact" description="Coulomb friction torque at each actuated joint (smoothed: fc tanh(qd / friction.vSmooth))"><Real unit="N.m" start="0.005"/></ScalarVariable>
    <ScalarVariable name="qTrue[1]" valueReference="21" causality="output" variability="continuous" initial="calculated" description="Actuated angle 1, exact (not quantized)"><Real unit="rad"/></ScalarVariable>
    <ScalarVariable name="qTrue[2]" valueReference="22" causality="output" variability="continuous" initial="calculated" description="Actuated angle 2, exact (not quantized)"><Real unit="rad"/></ScalarVariable>
    <ScalarVariable name="phid[1]" valueReference="23" causality="output" variability="continuous" initial="calculated" description="Angular velocity of distal link 1"><Real unit="rad/s"/></ScalarVariable>
    <ScalarVariable name="phid[2]" valueReference="24" causality="output" variability="continuous" initial="calculated" description="Angular velocity of distal link 2"><Real unit="rad/s"/></ScalarVariable>
    <ScalarVariable name="ee.vx" valueReference="25" causality="output" variability="continuous" initial="calculated" description="End-effector velocity, x"><Real unit="m/s"/></ScalarVariable>
    <ScalarVariable name="ee.vy" valueReference="26" causality="output" variability="continuous" initial="calculated" description="End-effector velocity, y"><Real unit="m/s"/></ScalarVariable>
    <ScalarVariable name="elbow1.x" valueReference="27" causality="output" variability="continuous" initial="calculated" description="Elbow B1, x"><Real unit="m"/></ScalarVariable>
    <ScalarVariable name="elbow1.y" valueReference="28" causality="output" variability="continuous" initial="calculated" description="Elbow B1, y"><Real unit="m"/></ScalarVariable>
    <ScalarVariable name="elbow2.x" valueReference="29" causality="output" variability="continuous" initial="calculated" description="Elbow B2, x"><Real unit="m"/></ScalarVariable>
    <ScalarVariable name="elbow2.y" valueReference="30" causality="output" variability="continuous" initial="calculated" description="Elbow B2, y"><Real unit="m"/></ScalarVariable>
    <ScalarVariable name="lambda[1]" valueReference="31" causality="output" variability="continuous" initial="calculated" description="Loop-closure multiplier, x row of Phi (force of leg 2 on leg 1 at C, sign convention M pdd + h + Phi_p^T lambda = Q)"><Real unit="N"/></ScalarVariable>
    <ScalarVariable name="lambda[2]" valueReference="32" causality="output" variability="continuous" initial="calculated" description="Loop-closure multiplier, y row of Phi"><Real unit="N"/></ScalarVariable>
    <ScalarVariable name="constraint.velocityResidual" valueReference="33" causality="output" variability="continuous" initial="calculated" description="Norm of the velocity constraint residual |Phi_p pd|"><Real unit="m/s"/></ScalarVariable>
    <ScalarVariable name="energy.potential" valueReference="34" causality="output" variability="continuous" initial="calculated" description="Potential energy in the (tilted) gravity field"><Real unit="J"/></ScalarVariable>
    <ScalarVariable name="energy.total" valueReference="35" causality="output" variability="continuous" initial="calculated" description="Kinetic + potential energy"><Real unit="J"/></ScalarVariable>
    <ScalarVariable name="tauApplied[1]" valueReference="36" causality="output" variability="continuous" initial="calculated" description="Torque applied by drive 1 after saturation at drive.tauMax"><Real unit="N.m"/></ScalarVariable>
    <ScalarVariable name="tauApplied[2]" valueReference="37" causality="output" variability="continuous" initial="calculated" description="Torque applied by drive 2 after saturation at drive.tauMax"><Real unit="N.m"/></ScalarVariable>
    <ScalarVariable name="saturated[1]" valueReference="38" causality="output" variability="discrete" initial="calculated" description="Drive 1 at its torque limit: |tau[1]| &gt; drive.tauMax (the current input, applied over the next step)"><Boolean/></ScalarVariable>
    <ScalarVariable name="saturated[2]" valueReference="39" causality="output" variability="discrete" initial="calculated" description="Drive 2 at its torque limit: |tau[2]| &gt; drive.tauMax (the current input, applied over the next step)"><Boolean/></ScalarVariable>
    <ScalarVariable name="assemblyMode" valueReference="40" causality="output" variability="discrete" initial="calculated" description="Current assembly mode, sign of kappa (+1 / -1; 0 exactly at kappa = 0)"><Integer/></ScalarVariable>
    <ScalarVariable name="solver.nSteps" valueReference="41" causality="output" variability="discrete" initial="calculated" description="Integrator steps taken since initialization (IDA internal steps, or accepted Dormand-Prince steps)"><Integer/></ScalarVariable>
    <ScalarVariable name="geometry.d" valueReference="42" causality="parameter" variability="fixed" initial="exact" description="Distance A1A2 between the base joints (A1 = (-d/2, 0), A2 = (d/2, 0))"><Real unit="m" start="0.118"/></ScalarVariable>
    <ScalarVariable name="geometry.l1" valueReference="43" causality="parameter" variability="fixed" initial="exact" description="Proximal link length"><Real unit="m" start="0.09"/></ScalarVariable>
    <ScalarVariable name="geometry.l2" valueReference="44" causality="parameter" variability="fixed" initial="exact" description="Distal link length"><Real unit="m" start="0.09"/></ScalarVariable>
    <ScalarVariable name="inertia.I1" valueReference="45" causality="parameter" variability="fixed" initial="exact" description="Proximal link + rotor inertia about Ai"><Real unit="kg.m2" start="0.00025"/></ScalarVariable>
    <ScalarVariable name="inertia.m1" valueReference="46" causality="parameter" variability="fixed" initial="exact" description="Proximal link mass (gravity only)"><Real unit="kg" start="0.1"/></ScalarVariable>
    <ScalarVariable name="inertia.s1" valueReference="47" causality="parameter" variability="fixed" initial="exact" description="Proximal COM distance from Ai (gravity only)"><Real unit="m" start="0.03"/></ScalarVariable>
    <ScalarVariable name="inertia.m2" valueReference="48" causality="parameter" variability="fixed" initial="exact" description="Distal link mass"><Real unit="kg" start="0.05"/></ScalarVariable>
    <ScalarVariable name="inertia.s2" valueReference="49" causality="parameter" variability="fixed" initial="exact" description="Distal COM distance from Bi"><Real unit="m" start="0.045"/></ScalarVariable>
    <ScalarVariable name="inertia.I2" valueReference="50" causality="parameter" variability="fixed" initial="exact" description="Distal link inertia about its COM"><Real unit="kg.m2" start="3.375e-05"/></ScalarVariable>
    <ScalarVariable name="payload.mp" valueReference="51" causality="parameter" variability="fixed" initial="exact" description="Payload point mass at C"><Real unit="kg" start="0.2"/></ScalarVariable>
    <ScalarVariable name="friction.vSmooth" valueReference="52" causality="parameter" variability="fixed" initial="exact" description="Coulomb smoothing velocity (tanh)"><Real unit="rad/s" start="0.01"/></ScalarVariable>
    <ScalarVariable name="drive.tauMax" valueReference="53" causality="parameter" variability="fixed" initial="exact" description="Drive torque limit (each axis)"><Real unit="N.m" start="1.5"/></ScalarVariable>
    <ScalarVariable name="gravity.g" valueReference="54" causality="parameter" variability="fixed" initial="exact" description="Gravity acceleration magnitude"><Real unit="m/s2" start="9.81"/></ScalarVariable>
    <ScalarVariable name="gravity.tilt" valueReference="55" causality="parameter" variability="fixed" initial="exact" description="Tilt of the robot plane: 0 = horizontal (no in-plane gravity), pi/2 = vertical (gravity along -y)"><Real unit="rad" start="0.0"/></ScalarVariable>
    <ScalarVariable name="encoder.countsPerRev" valueReference="56" causality="parameter" variability="fixed" initial="exact" description="Encoder resolution of the q outputs, counts per revolution (0 = ideal)"><Integer min="0" start="0"/></ScalarVariable>
    <ScalarVariable name="solver.rtol" valueReference="57" causality="parameter" variability="fixed" initial="exact" description="Integrator relative tolerance (local error per step)"><Real unit="1" start="1e-08"/></ScalarVariable>
    <ScalarVariable name="solver.atol" valueReference="58" causality="parameter" variability="fixed" initial="exact" description="Integrator absolute tolerance (rad, rad/s on the differential variables)"><Real unit="1" start="1e-10"/></ScalarVariable>
    <ScalarVariable name="solver.maxStep" valueReference="59" causality="parameter" variability="fixed" initial="exact" description="Integrator maximum internal step (0 = unlimited)"><Real unit="s" start="0.0"/></ScalarVariable>
    <ScalarVariable name="solver.nResidualEvals" valueReference="60" causality="output" variability="discrete" initial="calculated" description="Residual evaluations by IDA (or KKT right-hand-side evaluations by Dormand-Prince) since initialization"><Integer/></ScalarVariable>
    <ScalarVariable name="solver.nJacobianEvals" valueReference="61" causality="output" variability="discrete" initial="calculated" description="Jacobian evaluations since initialization (IDA; Dormand-Prince needs none)"><Integer/></ScalarVariable>
    <ScalarVariable name="constraint.residualSolver" valueReference="62" causality="output" variability="continuous" initial="calculated" description="Loop-closure residual of the integrator's solution at the communication point before the projection onto the constraints (a measure of the solver's accuracy; constraint.residual is after it)"><Real unit="m"/></ScalarVariable>
    <ScalarVariable name="solver.method" valueReference="63" causality="parameter" variability="fixed" initial="exact" description="Integrator, all on SUNDIALS with projection onto the constraints at every communication point: 3 = ARKODE ERKStep classic RK4 at a fixed step on the index-1 ODE (steps &lt;= 1 ms x (solver.rtol / 1e-8)^(1/4) and &lt;= solver.maxStep; no cost for a torque change; default), 2 = ARKODE explicit Dormand-Prince 5(4), adaptive (error controlled by solver.rtol, solver.atol), 1 = IDA on the index-2 DAE (cheapest with constant torques, restarted at every torque change)"><Integer min="1" max="3" start="3"/></ScalarVariable>
    <ScalarVariable name="fext.x" valueReference="64" causality="input" variability="continuous" description="External force on the end-effector C, x (base frame; a push, a knock, an unmodelled load)"><Real unit="N" start="0.0"/></ScalarVariable>
    <ScalarVariable name="fext.y" valueReference="65" causality="input" variability="continuous" description="External force on the end-effector C, y (base frame)"><Real unit="N" start="0.0"/></ScalarVariable>
    <ScalarVariable name="tauActed[1]" valueReference="66" causality="output" variability="continuous" initial="calculated" description="Torque that drive 1 applied over the last communication step: tau[1] as held during that step, saturated at drive.tauMax (0 before the first step); unlike tauApplied[1], independent of the current input"><Real unit="N.m"/></ScalarVariable>
    <ScalarVariable name="tauActed[2]" valueReference="67" causality="output" variability="continuous" initial="calculated" description="Torque that drive 2 applied over the last communication step: tau[2] as held during that step, saturated at drive.tauMax (0 before the first step); unlike tauApplied[2], independent of the current input"><Real unit="N.m"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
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
      <Unknown index="37" dependencies="2"/>
      <Unknown index="38" dependencies="3"/>
      <Unknown index="39" dependencies="2"/>
      <Unknown index="40" dependencies="3"/>
      <Unknown index="41" dependencies=""/>
      <Unknown index="42" dependencies=""/>
      <Unknown index="61" dependencies=""/>
      <Unknown index="62" dependencies=""/>
      <Unknown index="63" dependencies=""/>
      <Unknown index="67" dependencies=""/>
      <Unknown index="68" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="4" dependencies="15 16 17 18 19 20 21 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 64"/>
      <Unknown index="5" dependencies="15 16 17 18 19 20 21 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 64"/>
      <Unknown index="6" dependencies="15 16 17 18 19 20 21 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 64"/>
      <Unknown index="7" dependencies="15 16 17 18 19 20 21 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 64"/>
      <Unknown index="8" dependencies="15 16 17 18 19 20 21 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 64"/>
      <Unknown index="9" dependencies="15 16 17 18 19 20 21 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 64"/>
      <Unknown index="10" dependencies="15 16 17 18 19 20 21 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 64"/>
      <Unknown index="11" dependencies="15 16 17 18 19 20 21 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 64"/>
      <Unknown index="12" dependencies="15 16 17 18 19 20 21 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 64"/>
      <Unknown index="13" dependencies="15 16 17 18 19 20 21 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 64"/>
      <Unknown index="14" dependencies="15 16 17 18 19 20 21 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 64"/>
      <Unknown index="22" dependencies="15 16 17 18 19 20 21 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 64"/>
      <Unknown index="23" dependencies="15 16 17 18 19 20 21 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 64"/>
      <Unknown index="24" dependencies="15 16 17 18 19 20 21 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 64"/>
      <Unknown index="25" dependencies="15 16 17 18 19 20 21 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 64"/>
      <Unknown index="26" dependencies="15 16 17 18 19 20 21 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 64"/>
      <Unknown index="27" dependencies="15 16 17 18 19 20 21 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 64"/>
      <Unknown index="28" dependencies="15 16 17 18 19 20 21 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 64"/>
      <Unknown index="29" dependencies="15 16 17 18 19 20 21 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 64"/>
      <Unknown index="30" dependencies="15 16 17 18 19 20 21 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 64"/>
      <Unknown index="31" dependencies="15 16 17 18 19 20 21 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 64"/>
      <Unknown index="32" dependencies="2 3 15 16 17 18 19 20 21 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 64"/>
      <Unknown index="33" dependencies="2 3 15 16 17 18 19 20 21 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 64"/>
      <Unknown index="34" dependencies="15 16 17 18 19 20 21 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 64"/>
      <Unknown index="35" dependencies="15 16 17 18 19 20 21 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 64"/>
      <Unknown index="36" dependencies="15 16 17 18 19 20 21 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 64"/>
      <Unknown index="37" dependencies="2 15 16 17 18 19 20 21 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 64"/>
      <Unknown index="38" dependencies="3 15 16 17 18 19 20 21 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 64"/>
      <Unknown index="39" dependencies="2 15 16 17 18 19 20 21 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 64"/>
      <Unknown index="40" dependencies="3 15 16 17 18 19 20 21 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 64"/>
      <Unknown index="41" dependencies="15 16 17 18 19 20 21 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 64"/>
      <Unknown index="42" dependencies="15 16 17 18 19 20 21 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 64"/>
      <Unknown index="61" dependencies="15 16 17 18 19 20 21 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 64"/>
      <Unknown index="62" dependencies="15 16 17 18 19 20 21 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 64"/>
      <Unknown index="63" dependencies="15 16 17 18 19 20 21 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 64"/>
      <Unknown index="67" dependencies="15 16 17 18 19 20 21 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 64"/>
      <Unknown index="68" dependencies="15 16 17 18 19 20 21 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 64"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
