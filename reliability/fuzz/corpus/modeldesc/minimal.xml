<?xml version="1.0"?>
<fmiModelDescription fmiVersion="2.0" guid="{x}" modelName="m"><CoSimulation modelIdentifier="M"/><ModelVariables><ScalarVariable name="q[1]" valueReference="3"><Real/></ScalarVariable><ScalarVariable name="tau[1]" valueReference="4294967299"><Integer/></ScalarVariable><ScalarVariable valueReference="1"/></ModelVariables></fmiModelDescription>
