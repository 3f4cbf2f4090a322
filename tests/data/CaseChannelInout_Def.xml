<?xml version="1.0" encoding="UTF-8" ?>
<!-- A channel with an inlet and an outlet, written for flexsph's importer test in the form of
     DualSPHysics' CaseTurekHronFSI2_DBC_Def.xml (its inout zones, velocitytimes3 inflow and
     Shifting parameters) with literal numbers in place of its #expressions, and no cylinder
     or flag: a 1.0 x 0.4 m channel at dp 0.02, mean inflow 0.2 m/s ramped over 1 s. -->
<case>
    <casedef>
        <constantsdef>
            <gravity x="0" y="0" z="0" />
            <rhop0 value="1000" />
            <gamma value="7" />
            <speedsound value="5" auto="false" />
            <coefh value="1.0" />
            <cflnumber value="0.2" />
        </constantsdef>
        <mkconfig boundcount="240" fluidcount="10" />
        <geometry>
            <definition dp="0.02">
                <pointmin x="-0.4" y="0" z="-0.2" />
                <pointmax x="1.4" y="0" z="0.6" />
            </definition>
            <commands>
                <mainlist>
                    <setdrawmode mode="full" />
                    <setmkfluid mk="0" />
                    <drawbox>
                        <boxfill>solid</boxfill>
                        <point x="0" y="-0.1" z="0.01" />
                        <size x="1.0" y="0.2" z="0.38" />
                    </drawbox>
                    <setmkfluid mk="1" />
                    <drawbox>
                        <boxfill>left</boxfill>
                        <point x="0" y="-0.1" z="0.01" />
                        <size x="1.0" y="0.2" z="0.38" />
                    </drawbox>
                    <setmkfluid mk="2" />
                    <drawbox>
                        <boxfill>right</boxfill>
                        <point x="0" y="-0.1" z="0.01" />
                        <size x="1.0" y="0.2" z="0.38" />
                    </drawbox>
                    <setmkbound mk="0" />
                    <drawbox>
                        <boxfill>solid</boxfill>
                        <point x="-0.3" y="-0.1" z="-0.05" />
                        <size x="1.6" y="0.2" z="0.04" />
                    </drawbox>
                    <drawbox>
                        <boxfill>solid</boxfill>
                        <point x="-0.3" y="-0.1" z="0.41" />
                        <size x="1.6" y="0.2" z="0.04" />
                    </drawbox>
                </mainlist>
            </commands>
        </geometry>
    </casedef>
    <execution>
        <special>
            <inout>
                <inoutzone>
                    <refilling value="0" />
                    <inputtreatment value="2" />
                    <layers value="8" />
                    <zone2d>
                        <particles mkfluid="1" direction="right" />
                    </zone2d>
                    <imposevelocity mode="1">
                        <velocitytimes3>
                            <timevalue time="0.0" v="0" v2="0.0" v3="0.0" z="0.01" z2="0.2" z3="0.39" />
                            <timevalue time="0.5" v="0" v2="0.15" v3="0.0" z="0.01" z2="0.2" z3="0.39" />
                            <timevalue time="1.0" v="0" v2="0.3" v3="0.0" z="0.01" z2="0.2" z3="0.39" />
                        </velocitytimes3>
                    </imposevelocity>
                    <imposerhop mode="2" />
                </inoutzone>
                <inoutzone>
                    <refilling value="2" />
                    <inputtreatment value="1" />
                    <layers value="8" />
                    <zone2d>
                        <particles mkfluid="2" direction="left" />
                    </zone2d>
                    <imposevelocity mode="2" />
                    <imposerhop mode="0" />
                </inoutzone>
            </inout>
        </special>
        <parameters>
            <parameter key="StepAlgorithm" value="2" />
            <parameter key="Kernel" value="2" />
            <parameter key="ViscoTreatment" value="2" />
            <parameter key="Visco" value="0.001" />
            <parameter key="DensityDT" value="1" />
            <parameter key="DensityDTvalue" value="0.1" />
            <parameter key="Shifting" value="3" />
            <parameter key="ShiftCoef" value="-20" />
            <parameter key="ShiftTFS" value="0.0" />
            <parameter key="TimeMax" value="0.3" />
            <parameter key="TimeOut" value="0.1" />
        </parameters>
    </execution>
</case>
