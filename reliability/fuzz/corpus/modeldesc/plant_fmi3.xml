<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="FiveBar" instantiationToken="{c075de03-915a-5520-b2db-34dbed86e712}" description="Planar five-bar parallel robot in full coordinates (index-2 GGL DAE on SUNDIALS IDA, or its index-1 ODE with projection on SUNDIALS ARKODE: fixed-step RK4, the default, or Dormand-Prince 5(4)); passes through Type 2 singularities" author="fivebar-crossing project" version="1.0" generationTool="plant_fmu/tools/fmu_modeldesc.py" variableNamingConvention="structured">
  <CoSimulation modelIdentifier="FiveBar" canHandleVariableCommunicationStepSize="true" canGetAndSetFMUState="true" canSerializeFMUState="true" providesIntermediateUpdate="false" hasEventMode="false"/>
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
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous" description="Simulation time" unit="s"/>
    <Float64 name="tau[1]" valueReference="1" description="Motor torque command, joint 1 (saturated at drive.tauMax)" causality="input" variability="continuous" unit="N.m" start="0.0"/>
    <Float64 name="tau[2]" valueReference="2" description="Motor torque command, joint 2 (saturated at drive.tauMax)" causality="input" variability="continuous" unit="N.m" start="0.0"/>
    <Float64 name="q[1]" valueReference="3" description="Actuated angle 1 as the encoder reports it (quantized if encoder.countsPerRev &gt; 0)" causality="output" variability="continuous" initial="calculated" unit="rad"/>
    <Float64 name="q[2]" valueReference="4" description="Actuated angle 2 as the encoder reports it (quantized if encoder.countsPerRev &gt; 0)" causality="output" variability="continuous" initial="calculated" unit="rad"/>
    <Float64 name="qd[1]" valueReference="5" description="Actuated joint velocity 1" causality="output" variability="continuous" initial="calculated" unit="rad/s"/>
    <Float64 name="qd[2]" valueReference="6" description="Actuated joint velocity 2" causality="output" variability="continuous" initial="calculated" unit="rad/s"/>
    <Float64 name="phi[1]" valueReference="7" description="Absolute angle of distal link 1 (from the x axis)" causality="output" variability="continuous" initial="calculated" unit="rad"/>
    <Float64 name="phi[2]" valueReference="8" description="Absolute angle of distal link 2 (from the x axis)" causality="output" variability="continuous" initial="calculated" unit="rad"/>
    <Float64 name="ee.x" valueReference="9" description="End-effector C, x (computed along leg 1)" causality="output" variability="continuous" initial="calculated" unit="m"/>
    <Float64 name="ee.y" valueReference="10" description="End-effector C, y (computed along leg 1)" causality="output" variability="continuous" initial="calculated" unit="m"/>
    <Float64 name="kappa" valueReference="11" description="sin(phi2 - phi1): signed Type 2 measure, sign = assembly mode" causality="output" variability="continuous" initial="calculated" unit="1"/>
    <Float64 name="constraint.residual" valueReference="12" description="Norm of the loop-closure position residual |Phi(p)| of the reported state" causality="output" variability="continuous" initial="calculated" unit="m"/>
    <Float64 name="energy.kinetic" valueReference="13" description="Kinetic energy" causality="output" variability="continuous" initial="calculated" unit="J"/>
    <Float64 name="q0[1]" valueReference="14" description="Initial actuated angle 1 (default: C = (0, 0.12) m with the reference working modes)" causality="parameter" variability="fixed" initial="exact" unit="rad" start="1.8472594687358428"/>
    <Float64 name="q0[2]" valueReference="15" description="Initial actuated angle 2" causality="parameter" variability="fixed" initial="exact" unit="rad" start="1.2943331848539505"/>
    <Float64 name="qd0[1]" valueReference="16" description="Initial actuated velocity 1" causality="parameter" variability="fixed" initial="exact" unit="rad/s" start="0.0"/>
    <Float64 name="qd0[2]" valueReference="17" description="Initial actuated velocity 2" causality="parameter" variability="fixed" initial="exact" unit="rad/s" start="0.0"/>
    <Int32 name="assemblyMode0" valueReference="18" description="Initial assembly mode a = +1 or -1 of the direct geometric model (= sign of kappa)" causality="parameter" variability="fixed" initial="exact" min="-1" max="1" start="1"/>
    <Float64 name="friction.fv" valueReference="19" description="Viscous friction coefficient at each actuated joint" causality="parameter" variability="fixed" initial="exact" unit="N.m.s/rad" start="0.002"/>
    <Float64 name="friction.fc" valueReference="20" description="Coulomb friction torque at each actuated joint (smoothed: fc tanh(qd / friction.vSmooth))" causality="parameter" variability="fixed" initial="exact" unit="N.m" start="0.005"/>
    <Float64 name="qTrue[1]" valueReference="21" description="Actuated angle 1, exact (not quantized)" causality="output" variability="continuous" initial="calculated" unit="rad"/>
    <Float64 name="qTrue[2]" valueReference="22" description="Actuated angle 2, exact (not quantized)" causality="output" variability="continuous" initial="calculated" unit="rad"/>
    <Float64 name="phid[1]" valueReference="23" description="Angular velocity of distal link 1" causality="output" variability="continuous" initial="calculated" unit="rad/s"/>
    <Float64 name="phid[2]" valueReference="24" description="Angular velocity of distal link 2" causality="output" variability="continuous" initial="calculated" unit="rad/s"/>
    <Float64 name="ee.vx" valueReference="25" description="End-effector velocity, x" causality="output" variability="continuous" initial="calculated" unit="m/s"/>
    <Float64 name="ee.vy" valueReference="26" description="End-effector velocity, y" causality="output" variability="continuous" initial="calculated" unit="m/s"/>
    <Float64 name="elbow1.x" valueReference="27" description="Elbow B1, x" causality="output" variability="continuous" initial="calculated" unit="m"/>
    <Float64 name="elbow1.y" valueReference="28" description="Elbow B1, y" causality="output" variability="continuous" initial="calculated" unit="m"/>
    <Float64 name="elbow2.x" valueReference="29" description="Elbow B2, x" causality="output" variability="continuous" initial="calculated" unit="m"/>
    <Float64 name="elbow2.y" valueReference="30" description="Elbow B2, y" causality="output" variability="continuous" initial="calculated" unit="m"/>
    <Float64 name="lambda[1]" valueReference="31" description="Loop-closure multiplier, x row of Phi (force of leg 2 on leg 1 at C, sign convention M pdd + h + Phi_p^T lambda = Q)" causality="output" variability="continuous" initial="calculated" unit="N"/>
    <Float64 name="lambda[2]" valueReference="32" description="Loop-closure multiplier, y row of Phi" causality="output" variability="continuous" initial="calculated" unit="N"/>
    <Float64 name="constraint.velocityResidual" valueReference="33" description="Norm of the velocity constraint residual |Phi_p pd|" causality="output" variability="continuous" initial="calculated" unit="m/s"/>
    <Float64 name="energy.potential" valueReference="34" description="Potential energy in the (tilted) gravity field" causality="output" variability="continuous" initial="calculated" unit="J"/>
    <Float64 name="energy.total" valueReference="35" description="Kinetic + potential energy" causality="output" variability="continuous" initial="calculated" unit="J"/>
    <Float64 name="tauApplied[1]" valueReference="36" description="Torque applied by drive 1 after saturation at drive.tauMax" causality="output" variability="continuous" initial="calculated" unit="N.m"/>
    <Float64 name="tauApplied[2]" valueReference="37" description="Torque applied by drive 2 after saturation at drive.tauMax" causality="output" variability="continuous" initial="calculated" unit="N.m"/>
    <Boolean name="saturated[1]" valueReference="38" description="Drive 1 at its torque limit: |tau[1]| &gt; drive.tauMax (the current input, applied over the next step)" causality="output" variability="discrete" initial="calculated"/>
    <Boolean name="saturated[2]" valueReference="39" description="Drive 2 at its torque limit: |tau[2]| &gt; drive.tauMax (the current input, applied over the next step)" causality="output" variability="discrete" initial="calculated"/>
    <Int32 name="assemblyMode" valueReference="40" description="Current assembly mode, sign of kappa (+1 / -1; 0 exactly at kappa = 0)" causality="output" variability="discrete" initial="calculated"/>
    <Int32 name="solver.nSteps" valueReference="41" description="Integrator steps taken since initialization (IDA internal steps, or accepted Dormand-Prince steps)" causality="output" variability="discrete" initial="calculated"/>
    <Float64 name="geometry.d" valueReference="42" description="Distance A1A2 between the base joints (A1 = (-d/2, 0), A2 = (d/2, 0))" causality="parameter" variability="fixed" initial="exact" unit="m" start="0.118"/>
    <Float64 name="geometry.l1" valueReference="43" description="Proximal link length" causality="parameter" variability="fixed" initial="exact" unit="m" start="0.09"/>
    <Float64 name="geometry.l2" valueReference="44" description="Distal link length" causality="parameter" variability="fixed" initial="exact" unit="m" start="0.09"/>
    <Float64 name="inertia.I1" valueReference="45" description="Proximal link + rotor inertia about Ai" causality="parameter" variability="fixed" initial="exact" unit="kg.m2" start="0.00025"/>
    <Float64 name="inertia.m1" valueReference="46" description="Proximal link mass (gravity only)" causality="parameter" variability="fixed" initial="exact" unit="kg" start="0.1"/>
    <Float64 name="inertia.s1" valueReference="47" description="Proximal COM distance from Ai (gravity only)" causality="parameter" variability="fixed" initial="exact" unit="m" start="0.03"/>
    <Float64 name="inertia.m2" valueReference="48" description="Distal link mass" causality="parameter" variability="fixed" initial="exact" unit="kg" start="0.05"/>
    <Float64 name="inertia.s2" valueReference="49" description="Distal COM distance from Bi" causality="parameter" variability="fixed" initial="exact" unit="m" start="0.045"/>
    <Float64 name="inertia.I2" valueReference="50" description="Distal link inertia about its COM" causality="parameter" variability="fixed" initial="exact" unit="kg.m2" start="3.375e-05"/>
    <Float64 name="payload.mp" valueReference="51" description="Payload point mass at C" causality="parameter" variability="fixed" initial="exact" unit="kg" start="0.2"/>
    <Float64 name="friction.vSmooth" valueReference="52" description="Coulomb smoothing velocity (tanh)" causality="parameter" variability="fixed" initial="exact" unit="rad/s" start="0.01"/>
    <Float64 name="drive.tauMax" valueReference="53" description="Drive torque limit (each axis)" causality="parameter" variability="fixed" initial="exact" unit="N.m" start="1.5"/>
    <Float64 name="gravity.g" valueReference="54" description="Gravity acceleration magnitude" causality="parameter" variability="fixed" initial="exact" unit="m/s2" start="9.81"/>
    <Float64 name="gravity.tilt" valueReference="55" description="Tilt of the robot plane: 0 = horizontal (no in-plane gravity), pi/2 = vertical (gravity along -y)" causality="parameter" variability="fixed" initial="exact" unit="rad" start="0.0"/>
    <Int32 name="encoder.countsPerRev" valueReference="56" description="Encoder resolution of the q outputs, counts per revolution (0 = ideal)" causality="parameter" variability="fixed" initial="exact" min="0" start="0"/>
    <Float64 name="solver.rtol" valueReference="57" description="Integrator relative tolerance (local error per step)" causality="parameter" variability="fixed" initial="exact" unit="1" start="1e-08"/>
    <Float64 name="solver.atol" valueReference="58" description="Integrator absolute tolerance (rad, rad/s on the differential variables)" causality="parameter" variability="fixed" initial="exact" unit="1" start="1e-10"/>
    <Float64 name="solver.maxStep" valueReference="59" description="Integrator maximum internal step (0 = unlimited)" causality="parameter" variability="fixed" initial="exact" unit="s" start="0.0"/>
    <Int32 name="solver.nResidualEvals" valueReference="60" description="Residual evaluations by IDA (or KKT right-hand-side evaluations by Dormand-Prince) since initialization" causality="output" variability="discrete" initial="calculated"/>
    <Int32 name="solver.nJacobianEvals" valueReference="61" description="Jacobian evaluations since initialization (IDA; Dormand-Prince needs none)" causality="output" variability="discrete" initial="calculated"/>
    <Float64 name="constraint.residualSolver" valueReference="62" description="Loop-closure residual of the integrator's solution at the communication point before the projection onto the constraints (a measure of the solver's accuracy; constraint.residual is after it)" causality="output" variability="continuous" initial="calculated" unit="m"/>
    <Int32 name="solver.method" valueReference="63" description="Integrator, all on SUNDIALS with projection onto the constraints at every communication point: 3 = ARKODE ERKStep classic RK4 at a fixed step on the index-1 ODE (steps &lt;= 1 ms x (solver.rtol / 1e-8)^(1/4) and &lt;= solver.maxStep; no cost for a torque change; default), 2 = ARKODE explicit Dormand-Prince 5(4), adaptive (error controlled by solver.rtol, solver.atol), 1 = IDA on the index-2 DAE (cheapest with constant torques, restarted at every torque change)" causality="parameter" variability="fixed" initial="exact" min="1" max="3" start="3"/>
    <Float64 name="fext.x" valueReference="64" description="External force on the end-effector C, x (base frame; a push, a knock, an unmodelled load)" causality="input" variability="continuous" unit="N" start="0.0"/>
    <Float64 name="fext.y" valueReference="65" description="External force on the end-effector C, y (base frame)" causality="input" variability="continuous" unit="N" start="0.0"/>
    <Float64 name="tauActed[1]" valueReference="66" description="Torque that drive 1 applied over the last communication step: tau[1] as held during that step, saturated at drive.tauMax (0 before the first step); unlike tauApplied[1], independent of the current input" causality="output" variability="continuous" initial="calculated" unit="N.m"/>
    <Float64 name="tauActed[2]" valueReference="67" description="Torque that drive 2 applied over the last communication step: tau[2] as held during that step, saturated at drive.tauMax (0 before the first step); unlike tauApplied[2], independent of the current input" causality="output" variability="continuous" initial="calculated" unit="N.m"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="3" dependencies=""/>
    <Output valueReference="4" dependencies=""/>
    <Output valueReference="5" dependencies=""/>
    <Output valueReference="6" dependencies=""/>
    <Output valueReference="7" dependencies=""/>
    <Output valueReference="8" dependencies=""/>
    <Output valueReference="9" dependencies=""/>
    <Output valueReference="10" dependencies=""/>
    <Output valueReference="11" dependencies=""/>
    <Output valueReference="12" dependencies=""/>
    <Output valueReference="13" dependencies=""/>
    <Output valueReference="21" dependencies=""/>
    <Output valueReference="22" dependencies=""/>
    <Output valueReference="23" dependencies=""/>
    <Output valueReference="24" dependencies=""/>
    <Output valueReference="25" dependencies=""/>
    <Output valueReference="26" dependencies=""/>
    <Output valueReference="27" dependencies=""/>
    <Output valueReference="28" dependencies=""/>
    <Output valueReference="29" dependencies=""/>
    <Output valueReference="30" dependencies=""/>
    <Output valueReference="31" dependencies=""/>
    <Output valueReference="32" dependencies=""/>
    <Output valueReference="33" dependencies=""/>
    <Output valueReference="34" dependencies=""/>
    <Output valueReference="35" dependencies=""/>
    <Output valueReference="36" dependencies="1"/>
    <Output valueReference="37" dependencies="2"/>
    <Output valueReference="38" dependencies="1"/>
    <Output valueReference="39" dependencies="2"/>
    <Output valueReference="40" dependencies=""/>
    <Output valueReference="41" dependencies=""/>
    <Output valueReference="60" dependencies=""/>
    <Output valueReference="61" dependencies=""/>
    <Output valueReference="62" dependencies=""/>
    <Output valueReference="66" dependencies=""/>
    <Output valueReference="67" dependencies=""/>
    <InitialUnknown valueReference="3" dependencies="14 15 16 17 18 19 20 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 63"/>
    <InitialUnknown valueReference="4" dependencies="14 15 16 17 18 19 20 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 63"/>
    <InitialUnknown valueReference="5" dependencies="14 15 16 17 18 19 20 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 63"/>
    <InitialUnknown valueReference="6" dependencies="14 15 16 17 18 19 20 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 63"/>
    <InitialUnknown valueReference="7" dependencies="14 15 16 17 18 19 20 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 63"/>
    <InitialUnknown valueReference="8" dependencies="14 15 16 17 18 19 20 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 63"/>
    <InitialUnknown valueReference="9" dependencies="14 15 16 17 18 19 20 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 63"/>
    <InitialUnknown valueReference="10" dependencies="14 15 16 17 18 19 20 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 63"/>
    <InitialUnknown valueReference="11" dependencies="14 15 16 17 18 19 20 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 63"/>
    <InitialUnknown valueReference="12" dependencies="14 15 16 17 18 19 20 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 63"/>
    <InitialUnknown valueReference="13" dependencies="14 15 16 17 18 19 20 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 63"/>
    <InitialUnknown valueReference="21" dependencies="14 15 16 17 18 19 20 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 63"/>
    <InitialUnknown valueReference="22" dependencies="14 15 16 17 18 19 20 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 63"/>
    <InitialUnknown valueReference="23" dependencies="14 15 16 17 18 19 20 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 63"/>
    <InitialUnknown valueReference="24" dependencies="14 15 16 17 18 19 20 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 63"/>
    <InitialUnknown valueReference="25" dependencies="14 15 16 17 18 19 20 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 63"/>
    <InitialUnknown valueReference="26" dependencies="14 15 16 17 18 19 20 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 63"/>
    <InitialUnknown valueReference="27" dependencies="14 15 16 17 18 19 20 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 63"/>
    <InitialUnknown valueReference="28" dependencies="14 15 16 17 18 19 20 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 63"/>
    <InitialUnknown valueReference="29" dependencies="14 15 16 17 18 19 20 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 63"/>
    <InitialUnknown valueReference="30" dependencies="14 15 16 17 18 19 20 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 63"/>
    <InitialUnknown valueReference="31" dependencies="1 2 14 15 16 17 18 19 20 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 63"/>
    <InitialUnknown valueReference="32" dependencies="1 2 14 15 16 17 18 19 20 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 63"/>
    <InitialUnknown valueReference="33" dependencies="14 15 16 17 18 19 20 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 63"/>
    <InitialUnknown valueReference="34" dependencies="14 15 16 17 18 19 20 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 63"/>
    <InitialUnknown valueReference="35" dependencies="14 15 16 17 18 19 20 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 63"/>
    <InitialUnknown valueReference="36" dependencies="1 14 15 16 17 18 19 20 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 63"/>
    <InitialUnknown valueReference="37" dependencies="2 14 15 16 17 18 19 20 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 63"/>
    <InitialUnknown valueReference="38" dependencies="1 14 15 16 17 18 19 20 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 63"/>
    <InitialUnknown valueReference="39" dependencies="2 14 15 16 17 18 19 20 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 63"/>
    <InitialUnknown valueReference="40" dependencies="14 15 16 17 18 19 20 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 63"/>
    <InitialUnknown valueReference="41" dependencies="14 15 16 17 18 19 20 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 63"/>
    <InitialUnknown valueReference="60" dependencies="14 15 16 17 18 19 20 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 63"/>
    <InitialUnknown valueReference="61" dependencies="14 15 16 17 18 19 20 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 63"/>
    <InitialUnknown valueReference="62" dependencies="14 15 16 17 18 19 20 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 63"/>
    <InitialUnknown valueReference="66" dependencies="14 15 16 17 18 19 20 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 63"/>
    <InitialUnknown valueReference="67" dependencies="14 15 16 17 18 19 20 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 63"/>
  </ModelStructure>
</fmiModelDescription>
